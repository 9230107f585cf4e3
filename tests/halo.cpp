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
  const Halo halo = build_tet_halo(mesh, comm, build_node_halo(mesh, comm));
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
  CHECK_THROWS_WITH(build_tet_halo(mesh, comm, build_node_halo(mesh, comm)),
                    Catch::Contains("duplicate owned GlobalCellIds"));
}

TEST_CASE("ghosts that do not match an owner are caught", "[Parallel][halo]") {
  Comm comm;
  if (comm.size() == 1) return;
  // Rank 1's first ghost tet takes the id of an owned tet of rank 0 with no corner on another
  // rank (whose id goes to the rendezvous without its nodes), of one at the interface (whose
  // nodes differ), or an id no piece owns.
  for (const std::string what : {"inner", "interface", "nowhere"}) {
    Mesh mesh = test::split_cube(8, comm);
    const Halo nodes = build_node_halo(mesh, comm);
    std::vector<bool> shared(mesh.num_nodes(), false);
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) shared[n] = nodes.owner[n] != comm.rank();
    for (const auto& list : nodes.send)
      for (auto n : list) shared[static_cast<std::size_t>(n)] = true;
    const auto first_ghost = static_cast<std::size_t>(
        std::find(mesh.tet_ghost.begin(), mesh.tet_ghost.end(), kGhost) - mesh.tet_ghost.begin());
    const GlobalId renamed = comm.max(comm.rank() == 1 ? mesh.tet_gid.at(first_ghost) : GlobalId{-1});
    GlobalId inner = -1, interface = -1;
    for (std::size_t t = 0; t < mesh.num_tets() && comm.rank() == 0; ++t) {
      if (mesh.tet_ghost[t] != kOwned || mesh.tet_gid[t] == renamed) continue;
      const auto v = mesh.tet(t);
      const bool at_interface = std::any_of(v.begin(), v.end(), [&](LocalId n) { return shared[n]; });
      (at_interface ? interface : inner) = mesh.tet_gid[t];
    }
    inner = comm.max(inner);
    interface = comm.max(interface);
    REQUIRE(inner >= 0);
    REQUIRE(interface >= 0);
    if (comm.rank() == 1)
      mesh.tet_gid[first_ghost] = what == "inner"       ? inner
                                  : what == "interface" ? interface
                                                        : std::numeric_limits<GlobalId>::max() / 4;
    CHECK_THROWS_WITH(build_tet_halo(mesh, comm, nodes),
                      Catch::Contains(what == "nowhere" ? "is owned by no piece" : "has other nodes"));
  }
}
