#include <catch2/catch.hpp>

#include <algorithm>

#include "hole.hpp"
#include "quality.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

struct Cut {
  Mesh mesh;
  Csr node_tets;
  std::vector<LocalId> neighbour, hole;
  std::vector<bool> in_hole;
  HoleBoundary boundary;
};

Cut cut(int n, double r_in, double r_out, const Comm& comm) {
  Cut c{test::cube_mesh(n, comm), {}, {}, {}, {}, {}};
  c.node_tets = node_to_tets(c.mesh);
  c.neighbour = face_neighbours(c.mesh);
  c.hole = test::tets_around_centre(c.mesh, r_in, r_out);
  c.in_hole.assign(c.mesh.num_tets(), false);
  for (auto t : c.hole) c.in_hole[t] = true;
  c.boundary = hole_boundary(c.mesh, c.hole, c.in_hole, c.neighbour);
  return c;
}


}  // namespace

TEST_CASE("a ball of tets leaves one closed shell enclosing its volume", "[hole]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut(6, 0, 0.3, comm);
  REQUIRE(c.boundary.num_shells() == 1);
  CHECK(c.boundary.volume() == Approx(test::tets_volume(c.mesh, c.hole)).epsilon(1e-12));
  const auto points = boundary_points(c.mesh, c.boundary);
  CHECK(boundary_defect(c.boundary, points).empty());
  CHECK(pinch_tets(c.mesh, c.node_tets, c.boundary, c.in_hole).empty());
  // One layer: every tet outside sharing a node with the ball, and only those.
  const auto layer = hole_layer(c.mesh, c.node_tets, c.hole, c.in_hole);
  std::vector<bool> touches(c.mesh.num_nodes(), false);
  for (auto t : c.hole)
    for (auto n : c.mesh.tet(static_cast<std::size_t>(t))) touches[n] = true;
  std::size_t expected = 0;
  for (std::size_t t = 0; t < c.mesh.num_tets(); ++t) {
    if (c.in_hole[t]) continue;
    bool near = false;
    for (auto n : c.mesh.tet(t)) near = near || touches[n];
    expected += near;
  }
  CHECK(layer.size() == expected);
}

TEST_CASE("a hollow region has an outer shell first and a cavity", "[hole]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut(8, 0.15, 0.4, comm);
  REQUIRE(c.boundary.num_shells() == 2);
  CHECK(c.boundary.shell_volume[0] > 0);
  CHECK(c.boundary.shell_volume[1] < 0);
  CHECK(c.boundary.volume() == Approx(test::tets_volume(c.mesh, c.hole)).epsilon(1e-12));
  CHECK(boundary_defect(c.boundary, boundary_points(c.mesh, c.boundary)).empty());
}

TEST_CASE("a boundary that crosses itself or is open is a defect", "[hole]") {
  const Comm comm;
  if (comm.size() > 1) return;
  auto c = cut(6, 0, 0.3, comm);
  auto points = boundary_points(c.mesh, c.boundary);
  // Push one boundary node through the far side of the ball.
  Point& p = points[0];
  for (int k = 0; k < 3; ++k) p[k] = 0.5 + 1.2 * (0.5 - p[k]);
  CHECK(boundary_defect(c.boundary, points).find("intersects itself") != std::string::npos);
  auto open = c.boundary;
  open.triangles.resize(open.triangles.size() - 3);
  CHECK(boundary_defect(open, boundary_points(c.mesh, open)).find("open") != std::string::npos);
}

TEST_CASE("two tets that share only an edge pinch the boundary there", "[hole]") {
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = test::cube_mesh(3, comm);
  const auto node_tets = node_to_tets(mesh);
  const auto neighbour = face_neighbours(mesh);
  // Two tets with exactly two common nodes.
  LocalId a = -1, b = -1;
  for (std::size_t t = 0; t < mesh.num_tets() && b < 0; ++t)
    for (std::size_t u = t + 1; u < mesh.num_tets() && b < 0; ++u) {
      int common = 0;
      for (auto x : mesh.tet(t))
        for (auto y : mesh.tet(u)) common += x == y;
      if (common == 2) a = static_cast<LocalId>(t), b = static_cast<LocalId>(u);
    }
  REQUIRE(b >= 0);
  std::vector<bool> in_hole(mesh.num_tets(), false);
  in_hole[a] = in_hole[b] = true;
  const std::vector<LocalId> hole{a, b};
  const auto boundary = hole_boundary(mesh, hole, in_hole, neighbour);
  const auto pinched = pinch_tets(mesh, node_tets, boundary, in_hole);
  REQUIRE_FALSE(pinched.empty());
  for (auto t : pinched) CHECK_FALSE(in_hole[t]);
}

TEST_CASE("a thin interface face brings the tet behind it; walls stay", "[hole]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut(6, 0, 0.3, comm);
  auto points = boundary_points(c.mesh, c.boundary);
  CHECK(tets_behind_thin_faces(c.boundary, points, 12.0).empty());  // Kuhn cubes: 45 degrees and up
  for (auto behind : c.boundary.across) CHECK(behind >= 0);         // an inner ball has no walls
  // Squash triangle 0: its first corner onto the middle of the opposite edge (almost).
  const auto* v = &c.boundary.triangles[0];
  for (int k = 0; k < 3; ++k)
    points[v[0]][k] = 0.5 * (points[v[1]][k] + points[v[2]][k]) + 1e-3 * (points[v[0]][k] - points[v[1]][k]);
  const auto behind = tets_behind_thin_faces(c.boundary, points, 12.0);
  CHECK(std::find(behind.begin(), behind.end(), c.boundary.across[0]) != behind.end());
  // A hole at a corner of the cube has wall triangles, which no angle brings anything behind.
  Mesh mesh = test::cube_mesh(3, comm);
  const auto node_tets = node_to_tets(mesh);
  std::vector<bool> in_hole(mesh.num_tets(), false);
  in_hole[0] = true;
  const std::vector<LocalId> hole{0};
  const auto corner = hole_boundary(mesh, hole, in_hole, face_neighbours(mesh));
  CHECK(std::count(corner.across.begin(), corner.across.end(), -1) > 0);
  CHECK(tets_behind_thin_faces(corner, boundary_points(mesh, corner), 90.0).size() ==
        static_cast<std::size_t>(std::count_if(corner.across.begin(), corner.across.end(), [](LocalId t) { return t >= 0; })));
}
