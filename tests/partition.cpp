#include <catch2/catch.hpp>

#include <algorithm>

#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("PT-Scotch balances the owned tets and ghosts agree with owners", "[Parallel][partition]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(6, comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  for (int parts : {comm.size(), 4}) {
    PartitionOptions options;
    options.parts = parts;
    const auto part = partition_tets(mesh, comm, options);
    std::vector<std::int64_t> count(parts, 0);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      REQUIRE(part[t] >= 0);
      REQUIRE(part[t] < parts);
      if (mesh.tet_ghost[t] == kOwned) ++count[part[t]];
    }
    for (auto& c : count) c = comm.sum(c);
    CHECK(imbalance(count) < 1.08);
    for (auto c : count) CHECK(c > 0);
  }
}

TEST_CASE("spreading by position is even to one tet", "[Parallel][partition]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(3, comm);
  const auto part = parts_by_position(mesh, comm);
  std::vector<std::int64_t> count(comm.size(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) ++count[part[t]];
  for (auto& c : count) c = comm.sum(c);
  const auto [lo, hi] = std::minmax_element(count.begin(), count.end());
  CHECK(*hi - *lo <= 1);
}

TEST_CASE("imbalance is max over mean", "[partition]") {
  CHECK(imbalance({10, 10}) == 1.0);
  CHECK(imbalance({15, 5}) == 1.5);
  CHECK(imbalance({0, 0}) == 1.0);
}

TEST_CASE("a partitioning does not depend on the ones the process made before it", "[Parallel][partition]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(6, comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  PartitionOptions four;
  four.parts = 4;
  const auto first = partition_tets(mesh, comm, four);
  PartitionOptions three;
  three.parts = 3;
  partition_tets(mesh, comm, three);
  CHECK(partition_tets(mesh, comm, four) == first);
}

TEST_CASE("spreading along a curve gives compact, even pieces of a mesh in any tet order", "[Parallel][partition]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(12, comm);
  // Tets in a scattered order (a fixed stride through the list), as a file may hold them.
  std::vector<LocalId> nodes(mesh.tet_nodes.size());
  std::vector<GlobalId> ids(mesh.num_tets());
  for (std::size_t k = 0, t = 0; k < mesh.num_tets(); ++k, t = (t + 7919) % mesh.num_tets()) {
    std::copy_n(mesh.tet_nodes.begin() + 4 * t, 4, nodes.begin() + 4 * k);
    ids[k] = mesh.tet_gid[t];
  }
  mesh.tet_nodes = nodes;
  mesh.tet_gid = ids;
  auto ghosts_after = [&](const std::vector<int>& part) {
    Mesh copy = mesh;
    migrate(copy, part, comm);
    return comm.sum(static_cast<std::int64_t>(copy.num_tets() - copy.num_owned_tets()));
  };
  const auto curve = parts_along_curve(mesh, comm);
  std::vector<std::int64_t> count(comm.size(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) ++count[curve[t]];
  for (auto& c : count) c = comm.sum(c);
  CHECK(imbalance(count) < 1.1);
  if (comm.size() > 1) CHECK(ghosts_after(curve) * 3 < ghosts_after(parts_by_position(mesh, comm)));
}
