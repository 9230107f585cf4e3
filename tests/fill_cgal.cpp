#include <catch2/catch.hpp>

#include <algorithm>

#include "fill_cgal.hpp"
#include "support.hpp"

using namespace remesh;

namespace {
// In free volume below the store, where the demo mesh's target size is about 0.1.
const Point kBelowStore{1.5, 0, -0.6};
}  // namespace

TEST_CASE("CGAL fills holes of the demo mesh with their boundary kept exactly", "[fill_cgal]") {
  for (double r_in : {0.0, 0.15}) {  // a ball, and a hollow ball (two shells)
    const auto c = test::demo_hole(kBelowStore, r_in, 0.3);
    REQUIRE(boundary_defect(c.boundary, c.points).empty());
    REQUIRE(c.boundary.num_shells() == (r_in > 0 ? 2u : 1u));
    const SizeAt size = [](const Point& p) { return p[0] < 1.5 ? 0.05 : 0.07; };
    CHECK(cgal_target_length(c.points, size) > 0.05);
    CHECK(cgal_target_length(c.points, size) < 0.07);
    FillOptions options;
    auto filled = cgal_fill(c.boundary, c.points, size, options);
    CHECK(filled.filler == Filler::Cgal);
    CHECK(fill_defect(c.boundary, c.points, filled).empty());
    CHECK(filled.new_points.size() > 0);  // finer than the old mesh
    options.max_sliver = options.max_skewness = 1e6;
    finish_fill(filled, c.boundary, c.points, size, options);
    CHECK(filled.size_conformity > 0.5);
    CHECK(filled.mean_radius_ratio > 0.5);
  }
}

TEST_CASE("CGAL against the store fills exactly or names the triangles it lost", "[fill_cgal]") {
  const auto c = test::demo_hole({1.5, 0, -0.25}, 0, 0.2);  // the store's underside is z = -0.17
  REQUIRE(boundary_defect(c.boundary, c.points).empty());
  REQUIRE(std::count(c.boundary.across.begin(), c.boundary.across.end(), -1) > 0);
  try {
    const auto filled = cgal_fill(c.boundary, c.points, [](const Point&) { return 0.05; }, FillOptions{});
    CHECK(fill_defect(c.boundary, c.points, filled).empty());
  } catch (const FillFailure& e) {
    CHECK_THAT(e.what(), Catch::Contains("are not Delaunay facets"));
  }
}

TEST_CASE("CGAL reports boundaries no flips can recover", "[fill_cgal]") {
  // The structured grid's points are co-spherical by the cube: many of its triangles are not
  // Delaunay facets, and no 2-3 or 3-2 flip turns the diagonal of a flat square.
  const Comm comm;
  const auto grid = test::cut_hole(8, 0.0, 0.42, comm);
  CHECK_THROWS_WITH(cgal_fill(grid.boundary, grid.points, [](const Point&) { return 0.1; }, FillOptions{}),
                    Catch::Contains("are not Delaunay facets"));
  // No tetrahedralisation of the Schönhardt prism lacks an inner point.
  const auto prism = test::schonhardt_prism();
  REQUIRE(boundary_defect(prism.boundary, prism.points).empty());
  CHECK_THROWS_WITH(cgal_fill(prism.boundary, prism.points, [](const Point&) { return 0.5; }, FillOptions{}),
                    Catch::Contains("are not Delaunay facets"));
}
