#include "surface_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace remesh {

namespace {
using V = std::array<double, 3>;
V sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const V& a) { return std::sqrt(dot(a, a)); }
}  // namespace

// The closest point by the Voronoi regions of the triangle's corners, edges and face
// (Ericson, Real-Time Collision Detection, 5.1.5).
double point_triangle_distance(const Point& p, const Point& a, const Point& b, const Point& c) {
  const V ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return norm(ap);
  const V bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return norm(bp);
  auto to = [&](double u, const V& along, const V& from) {
    return norm({from[0] - u * along[0], from[1] - u * along[1], from[2] - u * along[2]});
  };
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return to(d1 / (d1 - d3), ab, ap);
  const V cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return norm(cp);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return to(d2 / (d2 - d6), ac, ap);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return to((d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b), bp);
  const double denominator = va + vb + vc;
  if (!(denominator > 0)) return std::min({norm(ap), norm(bp), norm(cp)});  // degenerate triangle
  const double v = vb / denominator, w = vc / denominator;
  return norm({ap[0] - v * ab[0] - w * ac[0], ap[1] - v * ab[1] - w * ac[1], ap[2] - v * ab[2] - w * ac[2]});
}

SurfaceDistance::SurfaceDistance(std::vector<std::array<Point, 3>> triangles) : triangles_(std::move(triangles)) {
  if (triangles_.empty()) return;
  Point hi = triangles_[0][0];
  lo_ = hi;
  for (const auto& t : triangles_)
    for (const auto& p : t)
      for (int k = 0; k < 3; ++k) lo_[k] = std::min(lo_[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  // About two triangles per cell of a cube-like grid over the patch's box.
  const double extent = std::max({hi[0] - lo_[0], hi[1] - lo_[1], hi[2] - lo_[2], 1e-300});
  const double side = extent / std::max(1.0, std::cbrt(static_cast<double>(triangles_.size()) / 2.0));
  for (int k = 0; k < 3; ++k) {
    cells_[k] = std::clamp(static_cast<int>(std::ceil((hi[k] - lo_[k]) / side)), 1, 1024);
    cell_[k] = std::max((hi[k] - lo_[k]) / cells_[k], 1e-300);
  }
  auto index = [&](double x, int k) {
    return std::clamp(static_cast<int>(std::floor((x - lo_[k]) / cell_[k])), 0, cells_[k] - 1);
  };
  const std::size_t total = static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2];
  std::vector<std::pair<std::int64_t, std::int32_t>> pairs;
  for (std::size_t t = 0; t < triangles_.size(); ++t) {
    std::array<int, 3> from{}, to{};
    for (int k = 0; k < 3; ++k) {
      const auto [mn, mx] = std::minmax({triangles_[t][0][k], triangles_[t][1][k], triangles_[t][2][k]});
      from[k] = index(mn, k);
      to[k] = index(mx, k);
    }
    for (int i = from[0]; i <= to[0]; ++i)
      for (int j = from[1]; j <= to[1]; ++j)
        for (int l = from[2]; l <= to[2]; ++l)
          pairs.emplace_back((static_cast<std::int64_t>(l) * cells_[1] + j) * cells_[0] + i, static_cast<std::int32_t>(t));
  }
  std::sort(pairs.begin(), pairs.end());
  start_.assign(total + 1, 0);
  for (const auto& [cell, t] : pairs) ++start_[static_cast<std::size_t>(cell) + 1];
  for (std::size_t c = 0; c < total; ++c) start_[c + 1] += start_[c];
  members_.reserve(pairs.size());
  for (const auto& [cell, t] : pairs) members_.push_back(t);
}

double SurfaceDistance::distance(const Point& p, double limit) const {
  if (triangles_.empty()) return limit;
  // Nothing is nearer than the grid's box.
  double outside = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::max({lo_[k] - p[k], 0.0, p[k] - (lo_[k] + cells_[k] * cell_[k])});
    outside += d * d;
  }
  if (std::sqrt(outside) >= limit) return limit;
  std::array<int, 3> at{};
  for (int k = 0; k < 3; ++k)
    at[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) / cell_[k])), 0, cells_[k] - 1);
  const double step = std::min({cell_[0], cell_[1], cell_[2]});
  const int rings = std::max({cells_[0], cells_[1], cells_[2]});
  double best = limit;
  // Ring r: the cells r steps from the cell of q, p's nearest point in the grid's box. A point
  // x of the box is at least |p - q|^2 + |q - x|^2 squared from p (q is p's projection on a
  // convex set), and |q - x| >= (r - 1) steps beyond ring r - 1: the bound that ends the search.
  // Measured on the demo's size spec: without the |p - q| term, every far-field node scanned
  // the whole grid, 1 s of a 3 s cycle.
  auto beyond = [&](int r) {
    const double along = std::max(0, r - 1) * step;
    return std::sqrt(outside + along * along);
  };
  auto cell_distance = [&](int i, int j, int l) {
    const std::array<int, 3> c{i, j, l};
    double squared = 0;
    for (int k = 0; k < 3; ++k) {
      const double from = lo_[k] + c[k] * cell_[k];
      const double d = std::max({from - p[k], 0.0, p[k] - (from + cell_[k])});
      squared += d * d;
    }
    return std::sqrt(squared);
  };
  for (int r = 0; r <= rings && best > beyond(r); ++r) {
    auto visit = [&](int i, int j, int l) {
      const std::size_t cell = (static_cast<std::size_t>(l) * cells_[1] + j) * cells_[0] + i;
      if (start_[cell] == start_[cell + 1] || cell_distance(i, j, l) >= best) return;
      for (auto m = start_[cell]; m < start_[cell + 1]; ++m) {
        const auto& t = triangles_[static_cast<std::size_t>(members_[m])];
        best = std::min(best, point_triangle_distance(p, t[0], t[1], t[2]));
      }
    };
    for (int i = std::max(0, at[0] - r); i <= std::min(cells_[0] - 1, at[0] + r); ++i)
      for (int j = std::max(0, at[1] - r); j <= std::min(cells_[1] - 1, at[1] + r); ++j) {
        if (std::abs(i - at[0]) == r || std::abs(j - at[1]) == r) {
          for (int l = std::max(0, at[2] - r); l <= std::min(cells_[2] - 1, at[2] + r); ++l) visit(i, j, l);
        } else {  // inside the ring's square: only its top and bottom layers are on the ring
          if (at[2] - r >= 0) visit(i, j, at[2] - r);
          if (r > 0 && at[2] + r < cells_[2]) visit(i, j, at[2] + r);
        }
      }
  }
  return best;
}

}  // namespace remesh
