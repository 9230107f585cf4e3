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
