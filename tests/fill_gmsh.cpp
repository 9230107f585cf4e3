#include <catch2/catch.hpp>

#include <cmath>

#include "fill_gmsh.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("Gmsh fills a hole with its boundary kept exactly, verified", "[fill_gmsh]") {
  const Comm comm;
  if (comm.size() > 1) return;
  for (auto algorithm : {FillAlgorithm::Hxt, FillAlgorithm::Delaunay}) {
    for (double r_in : {0.0, 0.15}) {  // a ball, and a hollow ball (two shells)
      const auto c = test::cut_hole(8, r_in, 0.42, comm);
      FillOptions options;
      options.algorithm = algorithm;
      const GmshFiller filler(options);
      const auto filled = filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; });
      CHECK(fill_defect(c.boundary, c.points, filled).empty());
      // Finer than the old mesh (edges 0.125 to 0.22): new nodes inside.
      CHECK(filled.new_points.size() > 0);
      CHECK(filled.max_sliver <= options.max_sliver);
      CHECK(filled.max_skewness <= options.max_skewness);
      CHECK(filled.min_dihedral > 5);
      CHECK(filled.filler == Filler::Gmsh);
      CHECK(filled.size_conformity > 0.75);
      CHECK(filled.mean_radius_ratio > 0.6);
    }
  }
}

TEST_CASE("a hole Gmsh fails on does not stop the next one from filling", "[fill_gmsh]") {
  // Gmsh's default of throwing from inside its mesher left it "busy" for the rest of the
  // process: every later hole came back without tets.
  const Comm comm;
  if (comm.size() > 1) return;
  const auto good = test::cut_hole(8, 0.0, 0.42, comm);
  auto overlapping = good;
  // One boundary node moved onto another: facets overlap, which both algorithms reject cleanly.
  // (A node reflected through the centre, whose triangles cross the hole, sent HXT's boundary
  // recovery into a segfault about once in ten runs.)
  overlapping.points[0] = overlapping.points[1];
  const auto size = [](const Point&) { return 0.1; };
  for (auto algorithm : {FillAlgorithm::Hxt, FillAlgorithm::Delaunay}) {
    FillOptions options;
    options.algorithm = algorithm;
    const GmshFiller filler(options);
    CHECK_THROWS_WITH(filler.fill(overlapping.boundary, overlapping.points, size), Catch::Contains("Gmsh: "));
    const auto filled = filler.fill(good.boundary, good.points, size);
    CHECK(fill_defect(good.boundary, good.points, filled).empty());
  }
}

TEST_CASE("a fill past the limits but no worse than what it replaces takes the corrected size", "[fill_gmsh]") {
  // Limits no fill meets: every attempt is past them, so without the tets it replaces to
  // compare with, which attempt is kept would be decided by a stray sliver.
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = test::cut_hole(8, 0.0, 0.42, comm);
  FillOptions options;
  options.max_sliver = options.max_skewness = 1.0001;
  options.size_factor = 1.0;  // Gmsh overshoots this by 20-60%: the first attempt is off
  // HXT's fills vary from run to run, and two corrections do not always land within the
  // tolerance (CI measured 0.897 once); Delaunay's are reproducible, and the correction is
  // the same code for both.
  options.algorithm = FillAlgorithm::Delaunay;
  const GmshFiller filler(options);
  // Coarse enough to stay cheap: every tet of every attempt is mended, the limits being unmet.
  const SizeAt size = [](const Point&) { return 0.1; };
  const ReplacedQuality poor{1e6, 1e6};
  const auto filled = filler.fill(c.boundary, c.points, size, poor);
  CHECK(fill_defect(c.boundary, c.points, filled).empty());
  REQUIRE(filled.sized_tets >= 200);
  // As many tets as the target implies, within the tolerance of fill_gmsh and the fill's variation.
  CHECK(static_cast<double>(filled.num_tets()) / filled.implied_tets == Approx(1).margin(0.1));
}

TEST_CASE("a filler starts a hole from the size factor its earlier fills measured", "[fill_gmsh]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = test::cut_hole(8, 0.0, 0.42, comm);
  FillOptions options;
  options.size_factor = 1.0;  // Gmsh overshoots this by 20-60%: the first fill is corrected
  options.algorithm = FillAlgorithm::Delaunay;  // reproducible (see above)
  const GmshFiller filler(options);
  const SizeAt size = [](const Point&) { return 0.06; };
  const auto first = filler.fill(c.boundary, c.points, size);
  REQUIRE(first.size_tries.size() >= 2);
  CHECK(first.size_tries.front().factor == 1.0);
  REQUIRE(first.inner_sized_tets >= 50);
  const auto second = filler.fill(c.boundary, c.points, size);
  REQUIRE_FALSE(second.size_tries.empty());
  CHECK(second.size_tries.front().factor < 0.9);
  // Closer to the target at once (this small hole's tets on its walls may still want a
  // correction: the factor is learned from the tets inside).
  CHECK(std::abs(second.size_tries.front().count_ratio - 1) < std::abs(first.size_tries.front().count_ratio - 1) - 0.05);
  CHECK(static_cast<double>(second.num_tets()) / second.implied_tets == Approx(1).margin(0.1));
}

TEST_CASE("a size callback that throws fails that fill only, with its error", "[fill_gmsh]") {
  // Unwound through Gmsh's mesher, the exception left Gmsh making no tets for every later hole.
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = test::cut_hole(8, 0.0, 0.42, comm);
  for (auto algorithm : {FillAlgorithm::Hxt, FillAlgorithm::Delaunay}) {
    FillOptions options;
    options.algorithm = algorithm;
    const GmshFiller filler(options);
    int calls = 0;
    const auto failing = [&calls](const Point&) -> double {
      if (++calls > 3) throw std::runtime_error("no size here");
      return 0.1;
    };
    CHECK_THROWS_WITH(filler.fill(c.boundary, c.points, failing), Catch::Contains("no size here"));
    const auto filled = filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; });
    CHECK(fill_defect(c.boundary, c.points, filled).empty());
  }
}
