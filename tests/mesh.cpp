#include <catch2/catch.hpp>

#include "mesh.hpp"
#include "predicates.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("tet faces point out of a positive tet", "[mesh]") {
  Mesh mesh;
  mesh.coords = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  mesh.node_gid = {0, 1, 2, 3};
  mesh.tet_nodes = {0, 1, 2, 3};
  mesh.tet_gid = {0};
  mesh.tet_ghost = {kOwned};
  for (int f = 0; f < 4; ++f) {
    const auto face = tet_face(mesh, 0, f);
    const LocalId opposite = mesh.tet(0)[f];
    // Seen from outside the face is counter-clockwise, so the tet's own vertex is behind it.
    CHECK(orientation(mesh.point(face[0]), mesh.point(face[1]), mesh.point(face[2]), mesh.point(opposite)) < 0);
  }
}

TEST_CASE("removing ghosts renumbers nodes and keeps arrays aligned", "[mesh]") {
  Comm comm(MPI_COMM_SELF);
  Mesh mesh = test::cube_mesh(1, comm);
  REQUIRE(mesh.num_tets() == 6);
  REQUIRE(mesh.num_tris() == 12);
  // Mark every tet but the last as a ghost, and the triangles of ghosts too.
  for (std::size_t t = 0; t + 1 < mesh.num_tets(); ++t) mesh.tet_ghost[t] = kGhost;
  std::fill(mesh.tri_ghost.begin(), mesh.tri_ghost.end(), kGhost);
  const auto kept_nodes = [&] {
    std::vector<GlobalId> ids;
    for (auto n : mesh.tet(5)) ids.push_back(mesh.node_gid[n]);
    return ids;
  }();
  mesh.remove_ghosts();
  REQUIRE(mesh.num_tets() == 1);
  CHECK(mesh.num_tris() == 0);
  CHECK(mesh.num_nodes() == 4);
  CHECK(mesh.tet_gid[0] == 5);
  for (int k = 0; k < 4; ++k) CHECK(mesh.node_gid[mesh.tet(0)[k]] == kept_nodes[k]);
  CHECK(mesh.node_fields.fields[0].size() == 4);
  CHECK(mesh.tet_fields.fields[0].size() == 1);
}
