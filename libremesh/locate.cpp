#include "locate.hpp"

#include <algorithm>
#include <cmath>

namespace remesh {

TetLocator::TetLocator(const std::vector<TetCorners>& tets) : maps_(tets.size()) {
  if (tets.empty()) return;
  std::vector<bool> flat(tets.size());
  for (std::size_t t = 0; t < tets.size(); ++t) {
    const auto& v = tets[t];
    const double e[3][3] = {{v[1][0] - v[0][0], v[2][0] - v[0][0], v[3][0] - v[0][0]},
                            {v[1][1] - v[0][1], v[2][1] - v[0][1], v[3][1] - v[0][1]},
                            {v[1][2] - v[0][2], v[2][2] - v[0][2], v[3][2] - v[0][2]}};
    const double c[9] = {e[1][1] * e[2][2] - e[1][2] * e[2][1], e[0][2] * e[2][1] - e[0][1] * e[2][2],
                         e[0][1] * e[1][2] - e[0][2] * e[1][1], e[1][2] * e[2][0] - e[1][0] * e[2][2],
                         e[0][0] * e[2][2] - e[0][2] * e[2][0], e[0][2] * e[1][0] - e[0][0] * e[1][2],
                         e[1][0] * e[2][1] - e[1][1] * e[2][0], e[0][1] * e[2][0] - e[0][0] * e[2][1],
                         e[0][0] * e[1][1] - e[0][1] * e[1][0]};
    const double det = e[0][0] * c[0] + e[0][1] * c[3] + e[0][2] * c[6];
    auto& map = maps_[t];
    map.origin = v[0];
    flat[t] = det == 0;
    if (!flat[t])
      for (int k = 0; k < 9; ++k) map.inverse[k] = c[k] / det;
  }
  lo_ = hi_ = tets.front()[0];
  for (const auto& t : tets)
    for (const auto& p : t)
      for (int k = 0; k < 3; ++k) {
        lo_[k] = std::min(lo_[k], p[k]);
        hi_[k] = std::max(hi_[k], p[k]);
      }
  // About one tet per bucket, buckets as cubic as the box allows.
  const double extent[3] = {hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]};
  const double volume = std::max(extent[0] * extent[1] * extent[2], 1e-300);
  const double side = std::cbrt(volume / static_cast<double>(tets.size()));
  for (int k = 0; k < 3; ++k) cells_[k] = std::clamp(static_cast<int>(extent[k] / side), 1, 512);
  // A bucket lists its tets by the distance of their centroid from its centre, in steps of half
  // a bucket: a point is most often in one of the first, so a query looks at a third as many
  // tets as in the order given, for a little more building.
  constexpr int kLevels = 8;
  std::vector<std::array<int, 6>> range(tets.size());  // lowest and highest cell
  std::vector<std::array<float, 3>> centroid(tets.size());  // in cells
  for (std::size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      double mn = tets[t][0][k], mx = mn;
      for (int v = 1; v < 4; ++v) {
        mn = std::min(mn, tets[t][v][k]);
        mx = std::max(mx, tets[t][v][k]);
      }
      range[t][k] = cell(mn, k);
      range[t][3 + k] = cell(mx, k);
      const double c = (tets[t][0][k] + tets[t][1][k] + tets[t][2][k] + tets[t][3][k]) / 4;
      centroid[t][k] = static_cast<float>(extent[k] > 0 ? (c - lo_[k]) / extent[k] * cells_[k] : 0.0);
    }
  const std::size_t buckets = static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2];
  // Entries counted, then placed, by (bucket, level).
  std::vector<std::int64_t> start(kLevels * buckets + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t t = 0; t < tets.size(); ++t) {
      if (flat[t]) continue;
      const auto& r = range[t];
      for (int k = r[2]; k <= r[5]; ++k)
        for (int j = r[1]; j <= r[4]; ++j)
          for (int i = r[0]; i <= r[3]; ++i) {
            const auto& c = centroid[t];
            const float di = c[0] - (i + 0.5f), dj = c[1] - (j + 0.5f), dk = c[2] - (k + 0.5f);
            const int level = std::min(kLevels - 1, static_cast<int>(2 * std::sqrt(di * di + dj * dj + dk * dk)));
            const std::size_t slot = kLevels * bucket(i, j, k) + static_cast<std::size_t>(level);
            if (pass == 0)
              ++start[slot + 1];
            else
              bucket_tets_[static_cast<std::size_t>(start[slot]++)] = static_cast<std::int32_t>(t);
          }
    }
    if (pass == 0) {
      for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
      bucket_tets_.resize(static_cast<std::size_t>(start.back()));
      bucket_offset_.resize(buckets + 1);
      for (std::size_t b = 0; b <= buckets; ++b) bucket_offset_[b] = start[kLevels * b];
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
  if (maps_.empty()) return std::nullopt;
  for (int k = 0; k < 3; ++k)
    if (p[k] < lo_[k] || p[k] > hi_[k]) return std::nullopt;
  constexpr double tolerance = -1e-12;  // a point on a shared face takes either tet
  const std::size_t b = bucket(cell(p[0], 0), cell(p[1], 1), cell(p[2], 2));
  for (std::int64_t e = bucket_offset_[b]; e < bucket_offset_[b + 1]; ++e) {
    const auto& map = maps_[static_cast<std::size_t>(bucket_tets_[e])];
    const double d[3] = {p[0] - map.origin[0], p[1] - map.origin[1], p[2] - map.origin[2]};
    const auto& m = map.inverse;
    const double w1 = m[0] * d[0] + m[1] * d[1] + m[2] * d[2];
    if (w1 < tolerance) continue;
    const double w2 = m[3] * d[0] + m[4] * d[1] + m[5] * d[2];
    if (w2 < tolerance) continue;
    const double w3 = m[6] * d[0] + m[7] * d[1] + m[8] * d[2];
    if (w3 < tolerance) continue;
    const double w0 = 1 - w1 - w2 - w3;
    if (w0 < tolerance) continue;
    return Location{bucket_tets_[e], {w0, w1, w2, w3}};
  }
  return std::nullopt;
}

}  // namespace remesh
