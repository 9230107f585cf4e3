#include <catch2/catch.hpp>

#include "global_ids.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("claimed id ranges are disjoint, consecutive and above every id in use", "[Parallel][global_ids]") {
  Comm comm;
  const Mesh mesh = test::split_cube(2, comm);  // nodes 0..26, tets 0..47, triangles 48..95
  const FreeIds free = first_free_ids(mesh, comm);
  CHECK(free.node == 27);
  CHECK(free.cell == 96);
  const std::int64_t count = comm.rank() + 2;
  const GlobalId first = claim_ids(count, free.cell, comm);
  const auto firsts = comm.allgather(first);
  const auto counts = comm.allgather(count);
  CHECK(firsts[0] == free.cell);
  for (int r = 1; r < comm.size(); ++r) CHECK(firsts[r] == firsts[r - 1] + counts[r - 1]);
}
