#include <catch2/catch.hpp>

#include <algorithm>

#include "adjacency.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("face neighbours of a cube mesh pair up and leave exactly the boundary", "[adjacency]") {
  Comm comm(MPI_COMM_SELF);
  const int n = 3;
  const Mesh mesh = test::cube_mesh(n, comm);
  const auto around = node_to_tets(mesh);
  const auto neighbour = face_neighbours(mesh);
  std::size_t open = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int f = 0; f < 4; ++f) {
      const LocalId other = neighbour[4 * t + f];
      REQUIRE(other != kNonManifold);
      if (other == kNoNeighbour) {
        ++open;
        continue;
      }
      const auto back = std::count(neighbour.begin() + 4 * other, neighbour.begin() + 4 * other + 4, static_cast<LocalId>(t));
      CHECK(back == 1);
    }
  CHECK(open == static_cast<std::size_t>(6 * 2 * n * n));  // two triangles per boundary square
  CHECK(open == mesh.num_tris());
}

TEST_CASE("face neighbours matched on several threads are those matched on one", "[adjacency]") {
  Comm comm(MPI_COMM_SELF);
  const Mesh mesh = test::cube_mesh(34, comm);  // nodes for three blocks of cores.hpp's loops
  REQUIRE(mesh.num_nodes() > 2 * kBlock);
  const auto one = face_neighbours(mesh, 1);
  CHECK(face_neighbours(mesh, 2) == one);
  CHECK(face_neighbours(mesh, 3) == one);
  CHECK(std::count(one.begin(), one.end(), kNoNeighbour) == static_cast<long>(mesh.num_tris()));
}

TEST_CASE("a face of three tets is non-manifold in all of them, a face of two pairs them", "[adjacency]") {
  Comm comm(MPI_COMM_SELF);
  Mesh mesh = test::cube_mesh(2, comm);
  const auto before = face_neighbours(mesh);
  const std::size_t copy = mesh.num_tets();
  for (int k = 0; k < 4; ++k) mesh.tet_nodes.push_back(mesh.tet_nodes[k]);  // tet 0 twice
  mesh.tet_gid.push_back(static_cast<GlobalId>(copy));
  mesh.tet_ghost.push_back(kOwned);
  const auto neighbour = face_neighbours(mesh);
  for (int f = 0; f < 4; ++f) {
    if (before[f] == kNoNeighbour) {
      CHECK(neighbour[f] == static_cast<LocalId>(copy));
      CHECK(neighbour[4 * copy + f] == 0);
    } else {
      CHECK(neighbour[f] == kNonManifold);
      CHECK(neighbour[4 * copy + f] == kNonManifold);
      const auto other = static_cast<std::size_t>(before[f]);
      CHECK(std::count(neighbour.begin() + 4 * other, neighbour.begin() + 4 * other + 4, kNonManifold) == 1);
    }
  }
  // Every other face as it was.
  for (std::size_t t = 1; t < copy; ++t)
    for (int f = 0; f < 4; ++f)
      if (before[4 * t + f] != 0) CHECK(neighbour[4 * t + f] == before[4 * t + f]);
}

TEST_CASE("node neighbours are the edges of the mesh, symmetric", "[adjacency]") {
  Comm comm(MPI_COMM_SELF);
  const Mesh mesh = test::cube_mesh(2, comm);
  const auto around = node_to_tets(mesh);
  const auto neighbours = node_neighbours(mesh, around);
  REQUIRE(neighbours.rows() == mesh.num_nodes());
  std::size_t directed = 0;
  for (std::size_t a = 0; a < neighbours.rows(); ++a)
    for (auto b : neighbours.row(a)) {
      ++directed;
      const auto back = neighbours.row(b);
      CHECK(std::count(back.begin(), back.end(), static_cast<LocalId>(a)) == 1);
    }
  // Kuhn cubes: the edges of a 2x2x2 grid are its 3*2*3*3 axis edges, 3*2*2*3 face diagonals
  // (one per square) and 8 cube diagonals.
  CHECK(directed == 2 * (54 + 36 + 8));
  // Node (1,1,1), the centre, has 14 neighbours in this triangulation.
  CHECK(neighbours.row(13).size() == 14);
}

TEST_CASE("a triangle finds the tet it bounds", "[adjacency]") {
  Comm comm(MPI_COMM_SELF);
  const Mesh mesh = test::cube_mesh(2, comm);
  const auto around = node_to_tets(mesh);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    const auto v = mesh.tri(s);
    int face = -1;
    const LocalId t = find_tet_with_face(mesh, around, {v[0], v[1], v[2]}, &face);
    REQUIRE(t >= 0);
    CHECK(sorted(tet_face(mesh, static_cast<std::size_t>(t), face)) == sorted({v[0], v[1], v[2]}));
  }
}

TEST_CASE("face neighbours of flagged nodes' faces are those of the whole mesh, the rest not looked at",
          "[adjacency]") {
  Comm comm(MPI_COMM_SELF);
  const Mesh mesh = test::cube_mesh(4, comm);
  const auto all = face_neighbours(mesh);
  std::vector<std::uint8_t> flagged(mesh.num_nodes(), 0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) flagged[n] = mesh.point(static_cast<LocalId>(n))[0] <= 0.5;
  const auto part = face_neighbours(mesh, flagged);
  REQUIRE(part.size() == all.size());
  std::size_t looked_at = 0, paired = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int f = 0; f < 4; ++f) {
      const auto face = tet_face(mesh, t, f);
      if (flagged[face[0]] && flagged[face[1]] && flagged[face[2]]) {
        ++looked_at;
        paired += part[4 * t + f] >= 0;
        CHECK(part[4 * t + f] == all[4 * t + f]);
      } else {
        CHECK(part[4 * t + f] == kNoNeighbour);
      }
    }
  CHECK(looked_at > 0);
  CHECK(paired > 0);
  CHECK(looked_at < 4 * mesh.num_tets());
}
