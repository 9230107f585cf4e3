#include <catch2/catch.hpp>

#include <chrono>
#include <ctime>
#include <thread>

#include "comm.hpp"

using namespace remesh;

TEST_CASE("reductions and scans see every rank", "[Parallel][comm]") {
  Comm comm;
  CHECK(comm.sum(std::int64_t{1}) == comm.size());
  CHECK(comm.max(comm.rank()) == comm.size() - 1);
  CHECK(comm.min(2.5 + comm.rank()) == 2.5);
  CHECK(comm.exclusive_scan(std::int64_t{comm.rank() + 1}) == std::int64_t{comm.rank()} * (comm.rank() + 1) / 2);
  const auto all = comm.allgather(std::int64_t{10 * comm.rank()});
  REQUIRE(all.size() == static_cast<std::size_t>(comm.size()));
  CHECK(all.back() == 10 * (comm.size() - 1));
}

TEST_CASE("exchange delivers each bucket to its rank, sliced by source", "[Parallel][comm]") {
  Comm comm;
  std::vector<std::vector<std::int64_t>> send(comm.size());
  for (int r = 0; r < comm.size(); ++r)
    for (int k = 0; k <= r + comm.rank(); ++k) send[r].push_back(1000 * comm.rank() + k);
  const auto got = comm.exchange(send);
  for (int r = 0; r < comm.size(); ++r) {
    const auto from = got.from(r);
    REQUIRE(from.size() == static_cast<std::size_t>(comm.rank() + r + 1));
    for (std::size_t k = 0; k < from.size(); ++k) CHECK(from[k] == 1000 * r + static_cast<std::int64_t>(k));
  }
}

TEST_CASE("one rank's error reaches every rank with the same message", "[Parallel][comm]") {
  Comm comm;
  const int failing = comm.size() - 1;
  const std::string mine = comm.rank() == failing ? "piece " + std::to_string(failing) + " is bad" : "";
  try {
    comm.raise_if_any(mine);
    FAIL("no exception");
  } catch (const CollectiveError& e) {
    CHECK(std::string(e.what()) == "piece " + std::to_string(failing) + " is bad");
  }
  CHECK_NOTHROW(comm.raise_if_any(""));
}

TEST_CASE("ranks waiting for a late one leave their cores free", "[Parallel][comm]") {
  Comm comm;
  if (comm.size() == 1) return;
  const auto cpu_seconds = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
  comm.barrier();
  const double cpu_before = cpu_seconds();
  const auto wall_before = std::chrono::steady_clock::now();
  if (comm.rank() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(400));
  comm.wait_for_all();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_before).count();
  const double cpu = cpu_seconds() - cpu_before;
  CHECK(wall >= 0.39);  // nobody left before rank 0 arrived
  if (comm.rank() != 0) CHECK(cpu < 0.2);  // spinning would take the whole 0.4 s
}
