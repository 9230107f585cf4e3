#include <catch2/catch.hpp>
#include <sched.h>

#include <algorithm>

#include "comm.hpp"
#include "cores.hpp"

using namespace remesh;

namespace {
// The oracle: this process's affinity mask, read directly.
cpu_set_t affinity_mask() {
  cpu_set_t set;
  CPU_ZERO(&set);
  REQUIRE(sched_getaffinity(0, sizeof set, &set) == 0);
  return set;
}
}  // namespace

TEST_CASE("a process may run on the cores of its affinity mask", "[cores]") {
  const cpu_set_t own = affinity_mask();
  CHECK(own_cores() == CPU_COUNT(&own));
  CHECK(own_cores() >= 1);
}

TEST_CASE("threads follow the share of the node's work, between 1 and the rank's own cores", "[cores][Parallel]") {
  const Comm comm;
  // The cores any rank on this node may use, from the masks themselves (the tests run on one
  // node).
  const cpu_set_t own = affinity_mask();
  cpu_set_t all;
  MPI_Allreduce(&own, &all, static_cast<int>(sizeof(cpu_set_t)), MPI_UNSIGNED_CHAR, MPI_BOR, comm.raw());
  // All work on rank 0: every core the node's ranks may use, up to its own; the others get one
  // thread each.
  const int threads = threads_for_work(comm, comm.rank() == 0 ? 1000 : 0);
  if (comm.rank() == 0) {
    CHECK(threads == std::min(CPU_COUNT(&all), CPU_COUNT(&own)));
  } else {
    CHECK(threads == 1);
  }
  // Equal work: each rank's share, never past its own cores (all of them when alone).
  const int even = threads_for_work(comm, 500);
  CHECK(even >= 1);
  CHECK(even <= own_cores());
  if (comm.size() == 1) CHECK(even == own_cores());
  // No work anywhere: one thread each.
  CHECK(threads_for_work(comm, 0) == 1);
}
