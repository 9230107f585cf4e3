#include <catch2/catch.hpp>

#include "fill.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

struct CutHole {
  Mesh mesh;
  HoleBoundary boundary;
  std::vector<Point> points;
};

CutHole cut_hole(int n, double r_in, double r_out, const Comm& comm) {
  CutHole c{test::cube_mesh(n, comm), {}, {}};
  const auto node_tets = node_to_tets(c.mesh);
  const auto hole = test::tets_around_centre(c.mesh, r_in, r_out);
  std::vector<bool> in_hole(c.mesh.num_tets(), false);
  for (auto t : hole) in_hole[t] = true;
  c.boundary = hole_boundary(c.mesh, hole, in_hole, face_neighbours(c.mesh, node_tets));
  c.points = boundary_points(c.mesh, c.boundary);
  return c;
}

}  // namespace

TEST_CASE("Gmsh fills a hole with its boundary kept exactly, verified", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  for (auto algorithm : {FillAlgorithm::Hxt, FillAlgorithm::Delaunay}) {
    for (double r_in : {0.0, 0.15}) {  // a ball, and a hollow ball (two shells)
      const auto c = cut_hole(8, r_in, 0.42, comm);
      FillOptions options;
      options.algorithm = algorithm;
      const HoleFiller filler(options);
      const auto filled = filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; });
      CHECK(fill_defect(c.boundary, c.points, filled).empty());
      // Finer than the old mesh (edges 0.125 to 0.22): new nodes inside.
      CHECK(filled.new_points.size() > 0);
      CHECK(filled.max_sliver <= options.max_sliver);
      CHECK(filled.max_skewness <= options.max_skewness);
      CHECK(filled.min_dihedral > 5);
    }
  }
}

TEST_CASE("verification catches a fill that is not exact", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut_hole(6, 0, 0.35, comm);
  const HoleFiller filler(FillOptions{});
  const auto good = filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; });
  REQUIRE(fill_defect(c.boundary, c.points, good).empty());
  auto missing = good;
  missing.tets.resize(missing.tets.size() - 4);
  CHECK_FALSE(fill_defect(c.boundary, c.points, missing).empty());
  auto flipped = good;
  std::swap(flipped.tets[0], flipped.tets[1]);
  CHECK(fill_defect(c.boundary, c.points, flipped).find("not positive") != std::string::npos);
  auto moved = good;
  if (!moved.new_points.empty()) {
    moved.new_points[0][0] += 10;  // far outside: its tets turn over
    CHECK_FALSE(fill_defect(c.boundary, c.points, moved).empty());
  }
}

TEST_CASE("a quality limit no fill can meet is a failure", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut_hole(6, 0, 0.35, comm);
  FillOptions options;
  options.max_sliver = 1.0001;
  const HoleFiller filler(options);
  CHECK_THROWS_AS(filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; }), FillFailure);
}
