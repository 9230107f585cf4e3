#include "surface_distance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vector3.hpp"

namespace remesh {

using namespace vec;

// By the Voronoi regions of the triangle's corners, edges and face (Ericson, Real-Time
// Collision Detection, 5.1.5).
Point closest_on_triangle(const Point& p, const Point& a, const Point& b, const Point& c) {
  const V ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const V bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  auto along = [](const Point& from, double u, const V& edge) {
    return Point{from[0] + u * edge[0], from[1] + u * edge[1], from[2] + u * edge[2]};
  };
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return along(a, d1 / (d1 - d3), ab);
  const V cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return along(a, d2 / (d2 - d6), ac);
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return along(b, (d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b));
  const double denominator = va + vb + vc;
  if (!(denominator > 0)) {  // degenerate triangle: its nearest corner
    const double da = norm(ap), db = norm(bp), dc = norm(cp);
    return da <= db && da <= dc ? a : (db <= dc ? b : c);
  }
  const double v = vb / denominator, w = vc / denominator;
  return {a[0] + v * ab[0] + w * ac[0], a[1] + v * ab[1] + w * ac[1], a[2] + v * ab[2] + w * ac[2]};
}

double point_triangle_distance(const Point& p, const Point& a, const Point& b, const Point& c) {
  return norm(sub(p, closest_on_triangle(p, a, b, c)));
}

namespace {
constexpr std::size_t kLeafTriangles = 4;

double box_distance_squared(const Point& p, const Point& lo, const Point& hi) {
  double squared = 0;
  for (int k = 0; k < 3; ++k) {
    const double d = std::max({lo[k] - p[k], 0.0, p[k] - hi[k]});
    squared += d * d;
  }
  return squared;
}
}  // namespace

SurfaceDistance::SurfaceDistance(std::vector<std::array<Point, 3>> triangles) : triangles_(std::move(triangles)) {
  if (triangles_.empty()) return;
  std::vector<Point> centre(triangles_.size());
  for (std::size_t t = 0; t < triangles_.size(); ++t)
    for (int k = 0; k < 3; ++k) centre[t][k] = (triangles_[t][0][k] + triangles_[t][1][k] + triangles_[t][2][k]) / 3;
  order_.resize(triangles_.size());
  for (std::size_t t = 0; t < order_.size(); ++t) order_[t] = static_cast<std::int32_t>(t);
  nodes_.reserve(2 * triangles_.size() / kLeafTriangles + 1);
  // Nodes in depth-first order; a node's children are built right after it, so the tree needs
  // no pointers beyond the second child's index.
  auto build = [&](auto&& self, std::size_t first, std::size_t last) -> std::int32_t {
    const auto index = static_cast<std::int32_t>(nodes_.size());
    nodes_.emplace_back();
    Point lo = triangles_[order_[first]][0], hi = lo;
    for (std::size_t i = first; i < last; ++i)
      for (const auto& c : triangles_[order_[i]])
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
    nodes_[index].lo = lo;
    nodes_[index].hi = hi;
    nodes_[index].first = static_cast<std::int32_t>(first);
    nodes_[index].count = static_cast<std::int32_t>(last - first);
    if (last - first <= kLeafTriangles) return index;
    // Split at the median centre along the box's longest side.
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
    const std::size_t middle = (first + last) / 2;
    std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(first),
                     order_.begin() + static_cast<std::ptrdiff_t>(middle), order_.begin() + static_cast<std::ptrdiff_t>(last),
                     [&](std::int32_t a, std::int32_t b) { return centre[a][axis] < centre[b][axis]; });
    self(self, first, middle);
    const std::int32_t second = self(self, middle, last);
    nodes_[index].count = 0;
    nodes_[index].second = second;
    return index;
  };
  build(build, 0, triangles_.size());
  for (const auto& t : triangles_)
    for (const auto& c : t)
      for (double x : c) scale_ = std::max(scale_, std::abs(x));
}

double SurfaceDistance::distance(const Point& p, double limit) const {
  return nearest(p, limit).distance;
}

Point SurfaceDistance::closest(const Point& p) const {
  return nearest(p, std::numeric_limits<double>::infinity()).at;
}

SurfaceDistance::Nearest SurfaceDistance::nearest(const Point& p, double limit) const {
  Nearest found{limit, p, -1};
  if (triangles_.empty()) return found;
  // Depth first, the nearer child first; a box farther than the best so far is skipped, so the
  // answer is the minimum over every triangle nearer than `limit`, as a search of all of them.
  // The box test allows for rounding (a triangle's distance is computed from differences of
  // coordinates, each off by an ulp of their size), so it never skips what the search of all
  // would find.
  const double slack = 1e-12 * (scale_ + std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}));
  double& best = found.distance;
  auto far_from = [&](const Node& node) {
    const double reach = best + slack;
    return box_distance_squared(p, node.lo, node.hi) > reach * reach;
  };
  std::array<std::int32_t, 128> stack{};
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const std::int32_t index = stack[--top];
    const Node& node = nodes_[static_cast<std::size_t>(index)];
    if (far_from(node)) continue;
    if (node.count > 0) {
      for (std::int32_t i = node.first; i < node.first + node.count; ++i) {
        const auto which = order_[static_cast<std::size_t>(i)];
        const auto& t = triangles_[static_cast<std::size_t>(which)];
        const Point q = closest_on_triangle(p, t[0], t[1], t[2]);
        const double d = norm(sub(p, q));
        if (d < best) found = {d, q, which};
      }
      continue;
    }
    const std::int32_t first = index + 1, second = node.second;
    const Node &a = nodes_[static_cast<std::size_t>(first)], &b = nodes_[static_cast<std::size_t>(second)];
    const bool first_nearer = box_distance_squared(p, a.lo, a.hi) <= box_distance_squared(p, b.lo, b.hi);
    stack[top++] = first_nearer ? second : first;  // popped last
    stack[top++] = first_nearer ? first : second;
  }
  return found;
}

}  // namespace remesh
