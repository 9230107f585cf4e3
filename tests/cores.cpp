#include <catch2/catch.hpp>
#include <sched.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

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

TEST_CASE("a parallel loop visits every item once, in blocks that do not depend on the threads", "[cores]") {
  const std::size_t n = 3 * kBlock + 17;
  for (int threads : {1, 2, 3, 8}) {
    std::vector<int> visits(n, 0);
    std::vector<std::size_t> block_of(n, 0);
    std::vector<double> sums(block_count(n), 0.0);
    parallel_for(threads, n, [&](std::size_t begin, std::size_t end, std::size_t block) {
      for (std::size_t i = begin; i < end; ++i) {
        ++visits[i];
        block_of[i] = block;
        sums[block] += 1.0 / static_cast<double>(i + 1);
      }
    });
    CHECK(std::all_of(visits.begin(), visits.end(), [](int v) { return v == 1; }));
    for (std::size_t i = 0; i < n; i += 997) CHECK(block_of[i] == i / kBlock);
    // Partial sums per block, each in item order: the same bits on any number of threads.
    std::vector<double> expected(block_count(n), 0.0);
    for (std::size_t i = 0; i < n; ++i) expected[i / kBlock] += 1.0 / static_cast<double>(i + 1);
    CHECK(sums == expected);
  }
  // No items: the body never runs.
  bool ran = false;
  parallel_for(2, 0, [&](std::size_t, std::size_t, std::size_t) { ran = true; });
  CHECK_FALSE(ran);
}

TEST_CASE("a parallel reduction combines the blocks' parts in block order, the same on any number of threads",
          "[cores]") {
  const std::size_t n = 3 * kBlock + 17;
  auto sum = [&](int threads) {
    return parallel_reduce(
        threads, n, std::pair<double, std::vector<std::size_t>>{},
        [](std::size_t begin, std::size_t end, auto& part) {
          for (std::size_t i = begin; i < end; ++i) part.first += 1.0 / static_cast<double>(i + 1);
          part.second.push_back(begin);
        },
        [](auto& all, const auto& part) {
          all.first += part.first;
          all.second.insert(all.second.end(), part.second.begin(), part.second.end());
        });
  };
  const auto one = sum(1);
  CHECK(one.second == std::vector<std::size_t>{0, kBlock, 2 * kBlock, 3 * kBlock});
  for (int threads : {2, 3, 8}) {
    const auto many = sum(threads);
    CHECK(many.first == one.first);  // the same bits
    CHECK(many.second == one.second);
  }
}

TEST_CASE("a parallel loop rethrows what a block threw, after every thread has ended", "[cores]") {
  const std::size_t n = 4 * kBlock;
  std::vector<int> visits(n, 0);
  auto loop = [&] {
    parallel_for(2, n, [&](std::size_t begin, std::size_t end, std::size_t block) {
      if (block == 3) throw std::runtime_error("block 3");
      for (std::size_t i = begin; i < end; ++i) ++visits[i];
    });
  };
  CHECK_THROWS_WITH(loop(), "block 3");
  // The other run's blocks all ran to their end (none is cut off by the throw elsewhere).
  CHECK(std::count(visits.begin(), visits.begin() + 2 * kBlock, 1) == static_cast<long>(2 * kBlock));
}
