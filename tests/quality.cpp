#include <catch2/catch.hpp>

#include <cmath>

#include "quality.hpp"

using namespace remesh;

namespace {
// The regular tet of edge 1.
const Point r0{0, 0, 0}, r1{1, 0, 0}, r2{0.5, std::sqrt(3.0) / 2, 0},
    r3{0.5, std::sqrt(3.0) / 6, std::sqrt(2.0 / 3.0)};
}  // namespace

TEST_CASE("the regular tet scores exactly 1", "[quality]") {
  CHECK(sliver(r0, r1, r2, r3) == Approx(1.0).epsilon(1e-12));
  CHECK(skewness(r0, r1, r2, r3) == Approx(1.0).epsilon(1e-12));
  const auto d = dihedral_angles(r0, r1, r2, r3);
  CHECK(d.min == Approx(std::acos(1.0 / 3.0) * 180 / kPi).epsilon(1e-12));
  CHECK(d.max == Approx(d.min).epsilon(1e-12));
  CHECK(triangle_min_angle(r0, r1, r2) == Approx(60.0));
  // Both are scale invariant.
  const Point s1{3, 0, 0}, s2{1.5, 3 * std::sqrt(3.0) / 2, 0}, s3{1.5, std::sqrt(3.0) / 2, 3 * std::sqrt(2.0 / 3.0)};
  CHECK(sliver(r0, s1, s2, s3) == Approx(1.0).epsilon(1e-12));
  CHECK(skewness(r0, s1, s2, s3) == Approx(1.0).epsilon(1e-12));
  CHECK(radius_ratio(r0, r1, r2, r3) == Approx(1.0).epsilon(1e-12));
  CHECK(radius_ratio(r0, s1, s2, s3) == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("the radius ratio of the corner tet is known and an inverted tet has none", "[quality]") {
  // The unit corner tet: r = 1 / (3 + sqrt 3), R = sqrt(3) / 2.
  const Point o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  CHECK(radius_ratio(o, x, y, z) == Approx(3.0 / (3.0 + std::sqrt(3.0)) / (std::sqrt(3.0) / 2)).epsilon(1e-12));
  CHECK(radius_ratio(o, y, x, z) == 0.0);
  CHECK(radius_ratio(o, x, y, {1, 1, 1e-6}) < 1e-4);
}

TEST_CASE("the corner tet's dihedral angles come out in either orientation; a flat tet's are 0 and 180", "[quality]") {
  // Right angles at the three edges through the corner, acos(1 / sqrt 3) at the other three.
  const Point o{0, 0, 0}, x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
  for (const auto& d : {dihedral_angles(o, x, y, z), dihedral_angles(o, y, x, z), dihedral_angles(z, x, y, o)}) {
    CHECK(d.min == Approx(std::acos(1 / std::sqrt(3.0)) * 180 / kPi).epsilon(1e-12));
    CHECK(d.max == Approx(90.0).epsilon(1e-12));
  }
  const auto flat = dihedral_angles(o, x, y, {0.3, 0.3, 0});
  CHECK(flat.min == Approx(0.0).margin(1e-9));
  CHECK(flat.max == Approx(180.0).epsilon(1e-12));
  const auto no_area = dihedral_angles(o, x, x, z);
  CHECK(no_area.min == 0.0);
}

TEST_CASE("a sliver, a needle and a flat tet are caught by the paper's thresholds", "[quality]") {
  // Sliver: four nearly coplanar points on a square, edges all about equal.
  const Point a{0, 0, 0}, b{1, 0, 0.02}, c{1, 1, 0}, d{0, 1, 0.02};
  CHECK(sliver(a, b, c, d) > 5);
  // Skewness alone misses a sliver: its circumsphere stays as small as its edges.
  CHECK(skewness(a, b, c, d) < 10);
  // Needle: a long thin tet; its circumsphere is huge compared with its volume.
  const Point n0{0, 0, 0}, n1{0.05, 0, 0}, n2{0, 0.05, 0}, n3{0.01, 0.01, 10};
  CHECK(sliver(n0, n1, n2, n3) > 5);
  CHECK(skewness(n0, n1, n2, n3) > 10);
  // Flat and inverted tets have no finite quality.
  CHECK(std::isinf(sliver(r0, r1, r2, {0.2, 0.2, 0})));
  CHECK(std::isinf(skewness(r0, r2, r1, r3)));
  CHECK(signed_volume(r0, r2, r1, r3) < 0);
}

TEST_CASE("triangle angles are accurate when tiny", "[quality]") {
  const double h = 1e-3;  // apex height over a unit base: the apex angles are ~2h rad
  const double angle = triangle_min_angle({0, 0, 0}, {1, 0, 0}, {0.5, h, 0});
  CHECK(angle == Approx(std::atan(2 * h) * 180 / kPi).epsilon(1e-9));
  CHECK(angle < 1.0);
  CHECK(triangle_min_angle({0, 0, 0}, {0, 0, 0}, {1, 0, 0}) == 0.0);
}

TEST_CASE("the best tet on a triangle: the regular one on an equilateral triangle, a poor one on a flat triangle",
          "[quality]") {
  const double s = std::sqrt(3.0) / 2;
  // The regular tet: lambda and kappa 1, so the badness at limits 5 and 10 is 1 / 5.
  const double equilateral = best_badness_on({0, 0, 0}, {1, 0, 0}, {0.5, s, 0}, 5, 10);
  CHECK(equilateral == Approx(0.2).epsilon(0.01));
  // Orientation and position do not matter.
  CHECK(best_badness_on({5, 5, 5}, {5.5, 5 + s, 5}, {6, 5, 5}, 5, 10) == Approx(equilateral).epsilon(1e-6));
  // A triangle with a 170 degree angle: every tet on it is past the limits, and the search
  // finds no worse a tet than a fine scan of apexes above it does.
  const Point a{0, 0, 0}, b{1, 0, 0}, c{0.5, 0.5 * std::tan(5 * M_PI / 180), 0};
  const double flat = best_badness_on(a, b, c, 5, 10);
  double scanned = std::numeric_limits<double>::infinity();
  for (double x = -0.5; x <= 1.5; x += 0.01)
    for (double y = -1; y <= 1; y += 0.01)
      for (double z = 0.05; z <= 1.5; z += 0.05)
        scanned = std::min(scanned, std::max(sliver(a, b, c, {x, y, z}) / 5, skewness(a, b, c, {x, y, z}) / 10));
  CHECK(flat > 1);
  CHECK(flat <= scanned * 1.01);
  CHECK(flat >= scanned * 0.9);
}
