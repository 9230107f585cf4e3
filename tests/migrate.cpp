#include <catch2/catch.hpp>

#include "check.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("migration keeps the global content and builds a complete ghost layer", "[Parallel][migrate]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(4, comm);
  const auto reference = content_digest(mesh, comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  CHECK(content_digest(mesh, comm) == reference);
  CHECK(comm.min(static_cast<std::int64_t>(mesh.num_owned_tets())) > 0);
  migrate(mesh, partition_tets(mesh, comm), comm);
  CHECK(content_digest(mesh, comm) == reference);
  const auto report = check_mesh(mesh, comm);
  for (const auto& line : report.examples) UNSCOPED_INFO(line);
  CHECK(report.valid());
  CHECK(report.owned_tets == 6 * 64);
  CHECK(report.owned_triangles == 6 * 2 * 16);
  CHECK(report.nodes == 125);
  if (comm.size() > 1) CHECK(report.ghost_tets > 0);

  // Rotate the parts: every tet moves, the mesh stays the same.
  std::vector<int> next(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) next[t] = (comm.rank() + 1) % comm.size();
  migrate(mesh, next, comm);
  CHECK(content_digest(mesh, comm) == reference);
  CHECK(check_mesh(mesh, comm).valid());
}

TEST_CASE("the tet halo migration returns is the one the rendezvous over every cell id finds", "[Parallel][migrate]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(4, comm);
  // Tet ids out of the order the tets are stored in, so that the lists' order is the ids'.
  for (auto& gid : mesh.tet_gid) gid = (gid * 37) % (6 * 64);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  auto same = [](const Halo& a, const Halo& b) { return a.owner == b.owner && a.send == b.send && a.recv == b.recv; };
  const Halo returned = migrate(mesh, partition_tets(mesh, comm), comm);
  CHECK(same(returned, build_tet_halo(mesh, comm, build_node_halo(mesh, comm))));
  std::size_t ghosts = 0;
  for (const auto& list : returned.recv) ghosts += list.size();
  if (comm.size() > 1) CHECK(ghosts > 0);
  // And after a rebuild of the ghost layer alone.
  const Halo rebuilt = rebuild_ghosts(mesh, comm);
  CHECK(same(rebuilt, build_tet_halo(mesh, comm, build_node_halo(mesh, comm))));
}

TEST_CASE("a rank that owns no cell takes part like any other", "[Parallel][migrate]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(1, comm);  // six tets, all on rank 0
  const auto reference = content_digest(mesh, comm);
  // Everything to the last rank: the others end up empty.
  migrate(mesh, std::vector<int>(mesh.num_tets(), comm.size() - 1), comm);
  if (comm.rank() != comm.size() - 1) {
    CHECK(mesh.num_tets() == 0);
    CHECK(mesh.num_nodes() == 0);
  }
  CHECK(content_digest(mesh, comm) == reference);
  CHECK(check_mesh(mesh, comm).valid());
  migrate(mesh, partition_tets(mesh, comm), comm);
  CHECK(content_digest(mesh, comm) == reference);
  CHECK(check_mesh(mesh, comm).valid());
}

TEST_CASE("a triangle on no owned tet cannot be placed", "[migrate]") {
  Comm comm(MPI_COMM_SELF);
  Mesh mesh = test::cube_mesh(1, comm);
  mesh.tri_nodes[0] = mesh.tri_nodes[1];  // now a degenerate triangle that bounds nothing
  CHECK_THROWS_WITH(triangle_tets(mesh), Catch::Contains("is not a face of any owned tet"));
}

TEST_CASE("the demo case keeps its content and ids through a split on any rank count", "[Parallel][migrate]") {
  Comm comm;
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  const auto reference = content_digest(mesh, comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  CHECK(content_digest(mesh, comm) == reference);
  const auto report = check_mesh(mesh, comm);
  for (const auto& line : report.examples) UNSCOPED_INFO(line);
  CHECK(report.valid());
}
