#include "locate.hpp"

#include <algorithm>
#include <cmath>

namespace remesh {

namespace {
double det(const Point& p0, const Point& p1, const Point& p2, const Point& p3) {
  const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]},
               z[3] = {p3[0] - p0[0], p3[1] - p0[1], p3[2] - p0[2]};
  return u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) + u[2] * (w[0] * z[1] - w[1] * z[0]);
}
}  // namespace

TetLocator::TetLocator(std::vector<TetCorners> tets) : tets_(std::move(tets)) {
  if (tets_.empty()) return;
  lo_ = hi_ = tets_.front()[0];
  for (const auto& t : tets_)
    for (const auto& p : t)
      for (int k = 0; k < 3; ++k) {
        lo_[k] = std::min(lo_[k], p[k]);
        hi_[k] = std::max(hi_[k], p[k]);
      }
  // About one tet per bucket, buckets as cubic as the box allows.
  const double extent[3] = {hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]};
  const double volume = std::max(extent[0] * extent[1] * extent[2], 1e-300);
  const double side = std::cbrt(volume / static_cast<double>(tets_.size()));
  for (int k = 0; k < 3; ++k) cells_[k] = std::clamp(static_cast<int>(extent[k] / side), 1, 512);
  std::vector<std::array<int, 6>> range(tets_.size());
  for (std::size_t t = 0; t < tets_.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      double mn = tets_[t][0][k], mx = mn;
      for (int v = 1; v < 4; ++v) {
        mn = std::min(mn, tets_[t][v][k]);
        mx = std::max(mx, tets_[t][v][k]);
      }
      range[t][k] = cell(mn, k);
      range[t][3 + k] = cell(mx, k);
    }
  bucket_offset_.assign(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2] + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::int64_t> fill(bucket_offset_.begin(), bucket_offset_.end() - 1);
    for (std::size_t t = 0; t < tets_.size(); ++t) {
      const auto& r = range[t];
      for (int i = r[0]; i <= r[3]; ++i)
        for (int j = r[1]; j <= r[4]; ++j)
          for (int k = r[2]; k <= r[5]; ++k) {
            if (pass == 0)
              ++bucket_offset_[bucket(i, j, k) + 1];
            else
              bucket_tets_[fill[bucket(i, j, k)]++] = static_cast<std::int32_t>(t);
          }
    }
    if (pass == 0) {
      for (std::size_t b = 1; b < bucket_offset_.size(); ++b) bucket_offset_[b] += bucket_offset_[b - 1];
      bucket_tets_.resize(bucket_offset_.back());
    }
  }
}

int TetLocator::cell(double x, int axis) const {
  const double extent = hi_[axis] - lo_[axis];
  const double t = extent > 0 ? (x - lo_[axis]) / extent : 0.0;
  return std::clamp(static_cast<int>(t * cells_[axis]), 0, cells_[axis] - 1);
}

std::size_t TetLocator::bucket(int i, int j, int k) const {
  return (static_cast<std::size_t>(k) * cells_[1] + j) * cells_[0] + i;
}

std::optional<Location> TetLocator::find(const Point& p) const {
  if (tets_.empty()) return std::nullopt;
  for (int k = 0; k < 3; ++k)
    if (p[k] < lo_[k] || p[k] > hi_[k]) return std::nullopt;
  const std::size_t b = bucket(cell(p[0], 0), cell(p[1], 1), cell(p[2], 2));
  for (std::int64_t e = bucket_offset_[b]; e < bucket_offset_[b + 1]; ++e) {
    const auto& v = tets_[static_cast<std::size_t>(bucket_tets_[e])];
    // Barycentric coordinates from the sub-volumes; a point on a shared face takes either tet.
    const double total = det(v[0], v[1], v[2], v[3]);
    if (total == 0) continue;
    Location at{bucket_tets_[e], {det(p, v[1], v[2], v[3]) / total, det(v[0], p, v[2], v[3]) / total,
                                  det(v[0], v[1], p, v[3]) / total, det(v[0], v[1], v[2], p) / total}};
    constexpr double tolerance = -1e-12;
    if (std::all_of(at.weights.begin(), at.weights.end(), [](double w) { return w >= tolerance; })) return at;
  }
  return std::nullopt;
}

}  // namespace remesh
