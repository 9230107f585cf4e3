#include "plane_triangulation.hpp"

#include <catch2/catch.hpp>

#include "error.hpp"

using namespace remesh;

namespace {

double area(const std::vector<std::array<double, 2>>& p, const std::array<std::int32_t, 3>& t) {
  const auto &a = p[static_cast<std::size_t>(t[0])], &b = p[static_cast<std::size_t>(t[1])],
             &c = p[static_cast<std::size_t>(t[2])];
  return ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) / 2;
}

}  // namespace

TEST_CASE("plane triangulation: a region with a hole, inside only, turning as its outline does") {
  // A 3 x 3 square counter-clockwise, a 1 x 1 hole in it clockwise.
  const std::vector<std::array<double, 2>> p{{0, 0}, {3, 0}, {3, 3}, {0, 3}, {1, 1}, {1, 2}, {2, 2}, {2, 1}};
  const std::vector<std::array<std::int32_t, 2>> e{{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}};
  const auto triangles = triangulate_plane_region(p, e);
  double total = 0;
  for (const auto& t : triangles) {
    CHECK(area(p, t) > 0);
    total += area(p, t);
  }
  CHECK(total == Approx(9 - 1));
  CHECK(triangles.size() == 8);  // n + 2 h - 2 for n points around h holes
}

TEST_CASE("plane triangulation: an outline that crosses itself, turns the wrong way or repeats a point is refused") {
  const std::vector<std::array<double, 2>> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const std::vector<std::array<std::int32_t, 2>> clockwise{{0, 3}, {3, 2}, {2, 1}, {1, 0}};
  CHECK_THROWS_WITH(triangulate_plane_region(square, clockwise), Catch::Contains("does not turn around the region"));
  const std::vector<std::array<std::int32_t, 2>> bow{{0, 1}, {1, 3}, {3, 2}, {2, 0}};  // a bow tie
  CHECK_THROWS_WITH(triangulate_plane_region(square, bow), Catch::Contains("crosses itself"));
  const std::vector<std::array<double, 2>> twice{{0, 0}, {1, 0}, {1, 1}, {1, 0}};
  const std::vector<std::array<std::int32_t, 2>> loop{{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  CHECK_THROWS_WITH(triangulate_plane_region(twice, loop), Catch::Contains("coincide"));
}
