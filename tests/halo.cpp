#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>

#include "halo.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("a node is owned by the lowest rank owning a tet around it", "[Parallel][halo]") {
  Comm comm;
  const Mesh mesh = test::split_cube(4, comm);
  const Halo halo = build_node_halo(mesh, comm);
  std::vector<int> lowest(mesh.num_nodes(), comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned)
      for (auto n : mesh.tet(t)) lowest[n] = comm.rank();
  // A node of an owned tet is owned here or by a lower rank; a node only ghosts use is not ours.
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    if (lowest[n] == comm.rank())
      CHECK(halo.owner[n] <= comm.rank());
    else
      CHECK(halo.owner[n] != comm.rank());
  }
  // Owners' values reach every copy.
  std::vector<double> value(mesh.num_nodes(), -1.0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (halo.owned(n, comm)) value[n] = static_cast<double>(mesh.node_gid[n]) * 0.5;
  halo.sync(comm, value);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) CHECK(value[n] == static_cast<double>(mesh.node_gid[n]) * 0.5);
}

TEST_CASE("ghost tets get their owners' values", "[Parallel][halo]") {
  Comm comm;
  const Mesh mesh = test::split_cube(4, comm);
  const Halo halo = build_tet_halo(mesh, comm);
  std::vector<std::int64_t> value(2 * mesh.num_tets(), -1);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) {
      CHECK(halo.owner[t] == comm.rank());
      value[2 * t] = mesh.tet_gid[t];
      value[2 * t + 1] = comm.rank();
    } else {
      CHECK(halo.owner[t] != comm.rank());
    }
  halo.sync(comm, value, 2);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    CHECK(value[2 * t] == mesh.tet_gid[t]);
    CHECK(value[2 * t + 1] == halo.owner[t]);
  }
}

TEST_CASE("copies of a node with different coordinates are caught", "[Parallel][halo]") {
  Comm comm;
  if (comm.size() == 1) return;
  Mesh mesh = test::split_cube(3, comm);
  const auto sharing = ranks_sharing_nodes(mesh, comm);
  // Every rank nudges its first shared node: its copies now disagree.
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (!sharing[n].empty() && comm.rank() == 1) {
      mesh.coords[3 * n] += 1e-12;
      break;
    }
  CHECK_THROWS_WITH(build_node_halo(mesh, comm), Catch::Contains("shared node") && Catch::Contains("coordinates"));
}

TEST_CASE("a cell id owned twice is caught", "[Parallel][halo]") {
  Comm comm;
  Mesh mesh = test::split_cube(2, comm);
  // Every copy of rank 0's first owned tet takes the id of its second: that id is now owned
  // twice, and no ghost is left pointing at the vanished one.
  std::vector<GlobalId> owned;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned && comm.rank() == 0) owned.push_back(mesh.tet_gid[t]);
  const GlobalId renamed = comm.min(owned.empty() ? std::numeric_limits<GlobalId>::max() : owned[0]);
  const GlobalId taken = comm.min(owned.empty() ? std::numeric_limits<GlobalId>::max() : owned[1]);
  for (auto& gid : mesh.tet_gid)
    if (gid == renamed) gid = taken;
  CHECK_THROWS_WITH(build_tet_halo(mesh, comm), Catch::Contains("duplicate owned GlobalCellIds"));
}
