#include <catch2/catch.hpp>

#include <cstdint>
#include <random>

#include "intersect.hpp"

using namespace remesh;

namespace {
const TetPoints unit{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
TetPoints shifted(const TetPoints& t, double dx, double dy, double dz) {
  TetPoints out = t;
  for (auto& p : out) p = {p[0] + dx, p[1] + dy, p[2] + dz};
  return out;
}
// Tets on a small integer grid, and the separating-axis theorem in 64-bit integers: every
// determinant of the test exact without any filter, the oracle for tets_overlap.
using Grid = std::array<std::array<std::int64_t, 3>, 4>;
using Vec = std::array<std::int64_t, 3>;
Vec minus(const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec cross(const Vec& u, const Vec& v) {
  return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}
std::int64_t dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
bool grid_overlap(const Grid& a, const Grid& b) {
  std::vector<Vec> axes;
  constexpr int edges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  constexpr int faces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  for (const Grid* t : {&a, &b})
    for (const auto& f : faces) axes.push_back(cross(minus((*t)[f[1]], (*t)[f[0]]), minus((*t)[f[2]], (*t)[f[0]])));
  for (const auto& ea : edges)
    for (const auto& eb : edges) axes.push_back(cross(minus(a[ea[1]], a[ea[0]]), minus(b[eb[1]], b[eb[0]])));
  for (const auto& n : axes) {
    if (n == Vec{0, 0, 0}) continue;
    std::int64_t a_lo = INT64_MAX, a_hi = INT64_MIN, b_lo = INT64_MAX, b_hi = INT64_MIN;
    for (const auto& p : a) a_lo = std::min(a_lo, dot(p, n)), a_hi = std::max(a_hi, dot(p, n));
    for (const auto& p : b) b_lo = std::min(b_lo, dot(p, n)), b_hi = std::max(b_hi, dot(p, n));
    if (a_hi <= b_lo || b_hi <= a_lo) return false;
  }
  return true;
}
}  // namespace

TEST_CASE("tets that only touch do not overlap", "[intersect]") {
  // Sharing a face, on opposite sides of it.
  const TetPoints across{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}};
  CHECK_FALSE(tets_overlap(unit, across));
  // Sharing an edge, a node; touching a face with a vertex; apart.
  const TetPoints on_edge{{{0, 0, 0}, {1, 0, 0}, {0.5, -1, 0}, {0.5, -0.5, -1}}};
  CHECK_FALSE(tets_overlap(unit, on_edge));
  CHECK_FALSE(tets_overlap(unit, shifted(unit, 1, 0, 0)));
  const TetPoints vertex_on_face{{{0.2, 0.2, 0}, {0.2, 0.2, -1}, {1, 0.2, -1}, {0.2, 1, -1}}};
  CHECK_FALSE(tets_overlap(unit, vertex_on_face));
  CHECK_FALSE(tets_overlap(unit, shifted(unit, 5, 5, 5)));
  // Two halves of the unit cube's corner region: the plane x = y separates them exactly.
  const TetPoints lower{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 1}}};
  const TetPoints upper{{{0, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, 1, 1}}};
  CHECK_FALSE(tets_overlap(lower, upper));
}

TEST_CASE("tets with a common interior overlap", "[intersect]") {
  CHECK(tets_overlap(unit, unit));
  CHECK(tets_overlap(unit, shifted(unit, 0.1, 0.1, 0.1)));
  // Sharing a face with the fourth vertex folded back to the same side: the moved-mesh case.
  const TetPoints folded{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.1, 0.1, 0.1}}};
  CHECK(tets_overlap(unit, folded));
  // Edge through edge, crossing like a cross: only an edge-edge axis could separate them.
  const TetPoints cross{{{0.25, 0.25, -0.5}, {0.25, 0.25, 0.5}, {-0.5, 0.3, 0.2}, {0.6, 0.2, 0.2}}};
  CHECK(tets_overlap(unit, cross));
  // A hair of overlap, below any floating-point tolerance.
  CHECK(tets_overlap(unit, shifted(unit, 1 - 1e-15, 0, 0)));
  CHECK_FALSE(tets_overlap(unit, shifted(unit, 1, 0, 0)));
}

TEST_CASE("overlap is symmetric and ignores vertex order", "[intersect]") {
  const TetPoints other{{{0.5, 0.5, 0.5}, {-0.2, 0.1, 0.3}, {0.3, -0.4, 0.2}, {0.1, 0.2, -0.6}}};
  const TetPoints reordered{{other[2], other[0], other[3], other[1]}};
  CHECK(tets_overlap(unit, other) == tets_overlap(other, unit));
  CHECK(tets_overlap(unit, other) == tets_overlap(unit, reordered));
}

TEST_CASE("a closed surface meets itself only where its triangles share corners", "[intersect]") {
  // The four faces of a tet: every pair shares an edge, nothing crosses.
  const std::vector<Point> corners{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<std::int32_t> faces{1, 2, 3, 0, 3, 2, 0, 1, 3, 0, 2, 1};
  CHECK(surface_self_intersections(corners, faces, 10).empty());

  // Disjoint triangles that cross; triangles sharing a corner whose opposite edge pierces the
  // other; a fold: sharing an edge, coplanar, on the same side.
  const std::vector<Point> p{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}, {0.6, 0.4, 1}};
  const std::vector<std::int32_t> crossing{0, 1, 2, 3, 4, 5};
  CHECK(surface_self_intersections(p, crossing) == std::vector<std::pair<std::int32_t, std::int32_t>>{{0, 1}});
  const std::vector<Point> q{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {1, 0.5, -1}, {0.5, 1, 1}};
  CHECK(surface_self_intersections(q, std::vector<std::int32_t>{0, 1, 2, 0, 3, 4}).size() == 1);
  const std::vector<Point> fold{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.5, 0}};
  CHECK(surface_self_intersections(fold, std::vector<std::int32_t>{0, 1, 2, 0, 1, 3}).size() == 1);
  // The same edge folded open (not coplanar), and coplanar on opposite sides: proper.
  const std::vector<Point> open{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.5, 0.2}, {0.3, -0.5, 0}};
  CHECK(surface_self_intersections(open, std::vector<std::int32_t>{0, 1, 2, 0, 1, 3}).empty());
  CHECK(surface_self_intersections(open, std::vector<std::int32_t>{0, 1, 2, 0, 4, 1}).empty());
  // A triangle with collinear corners is reported with itself.
  const std::vector<Point> flat{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  CHECK(surface_self_intersections(flat, std::vector<std::int32_t>{0, 1, 2}) ==
        std::vector<std::pair<std::int32_t, std::int32_t>>{{0, 0}});
}

TEST_CASE("overlap agrees with an exact integer separating-axis test, degenerate contacts included", "[intersect]") {
  // Corners on a 5^3 grid: shared corners, coplanar faces, collinear edges and flat tets are
  // common, so both the double filter's quick answers and its exact fall-back are exercised;
  // the grid is placed far from the origin at a fine spacing (differences stay exact) so that
  // the filter works near the rounding of large coordinates.
  std::mt19937 random(11);
  std::uniform_int_distribution<int> coordinate(0, 4);
  const double origin = 1000.0, spacing = std::ldexp(1.0, -20);
  std::int64_t overlapping = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Grid ga, gb;
    for (Grid* g : {&ga, &gb})
      for (auto& p : *g)
        for (auto& x : p) x = coordinate(random);
    auto place = [&](const Grid& g) {
      TetPoints t;
      for (int v = 0; v < 4; ++v)
        for (int k = 0; k < 3; ++k) t[v][k] = origin + spacing * static_cast<double>(g[v][k]);
      return t;
    };
    const bool expected = grid_overlap(ga, gb);
    overlapping += expected;
    REQUIRE(tets_overlap(place(ga), place(gb)) == expected);
  }
  CHECK(overlapping > 1000);
  CHECK(overlapping < 19000);
}

namespace {

// Whether segment pq crosses triangle abc, for points in general position (exact signs).
bool segment_crosses(const Point& p, const Point& q, const Point& a, const Point& b, const Point& c) {
  const int sp = orientation(a, b, c, p), sq = orientation(a, b, c, q);
  if (sp == 0 || sq == 0 || sp == sq) return false;
  const int s1 = orientation(p, q, a, b), s2 = orientation(p, q, b, c), s3 = orientation(p, q, c, a);
  return s1 == s2 && s2 == s3;
}

}  // namespace

TEST_CASE("a surface's crossing triangles are all found, whatever their sizes", "[intersect]") {
  // A soup of triangles of random corners, small ones and a few large ones across many of them
  // (a hole's boundary is graded too): in general position two triangles meet exactly when an
  // edge of one crosses the other, which all pairs are tested for here.
  std::mt19937 random(5);
  std::uniform_real_distribution<double> unit(0, 1), offset(-0.06, 0.06);
  std::vector<Point> points;
  std::vector<std::int32_t> triangles;
  for (int t = 0; t < 600; ++t) {
    const double scale = t % 50 == 0 ? 8.0 : 1.0;
    const Point centre{unit(random), unit(random), unit(random)};
    for (int k = 0; k < 3; ++k) {
      triangles.push_back(static_cast<std::int32_t>(points.size()));
      points.push_back({centre[0] + scale * offset(random), centre[1] + scale * offset(random),
                        centre[2] + scale * offset(random)});
    }
  }
  std::vector<std::pair<std::int32_t, std::int32_t>> expected;
  const auto count = static_cast<std::int32_t>(triangles.size() / 3);
  auto corner = [&](std::int32_t t, int k) -> const Point& { return points[triangles[3 * t + k]]; };
  for (std::int32_t i = 0; i < count; ++i)
    for (std::int32_t j = i + 1; j < count; ++j) {
      bool meet = false;
      for (int e = 0; e < 3 && !meet; ++e) {
        meet = segment_crosses(corner(i, e), corner(i, (e + 1) % 3), corner(j, 0), corner(j, 1), corner(j, 2)) ||
               segment_crosses(corner(j, e), corner(j, (e + 1) % 3), corner(i, 0), corner(i, 1), corner(i, 2));
      }
      if (meet) expected.emplace_back(i, j);
    }
  REQUIRE(expected.size() > 50);
  CHECK(surface_self_intersections(points, triangles, expected.size() + 10) == expected);
  // With a limit it stops there, with pairs from the list.
  const auto first = surface_self_intersections(points, triangles, 1);
  REQUIRE(first.size() == 1);
  CHECK(std::binary_search(expected.begin(), expected.end(), first.front()));
}
