#include <catch2/catch.hpp>

#include "predicates.hpp"
#include "quality.hpp"

using namespace remesh;

TEST_CASE("orientation is exact where the floating-point determinant is not", "[predicates]") {
  const Point a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0}, d{0, 0, 1};
  CHECK(orientation(a, b, c, d) == 1);
  CHECK(orientation(a, c, b, d) == -1);
  CHECK(orientation(a, b, c, {0.3, 0.7, 0}) == 0);
  // A tiny tet: its determinant (1e-360) underflows to zero in doubles.
  const double s = 1e-120;
  const Point ta{0, 0, 0}, tb{s, 0, 0}, tc{0, s, 0}, td{0, 0, s};
  CHECK(signed_volume(ta, tb, tc, td) == 0.0);
  CHECK(orientation(ta, tb, tc, td) == 1);
  // Nearly flat: the fourth point a hair above the plane of the others, far from the origin.
  const Point fa{1e8, 1e8, 0}, fb{1e8 + 1, 1e8, 0}, fc{1e8, 1e8 + 1, 0};
  CHECK(orientation(fa, fb, fc, {1e8 + 0.5, 1e8 + 0.5, 1e-300}) == 1);
  CHECK(orientation(fa, fb, fc, {1e8 + 0.5, 1e8 + 0.5, -1e-300}) == -1);
}
