#include <catch2/catch.hpp>

#include <chrono>
#include <string>
#include <thread>

#include "stopwatch.hpp"

using namespace remesh;

namespace {
std::size_t occurrences(const std::string& text, const std::string& word) {
  std::size_t count = 0;
  for (auto at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++count;
  return count;
}
}  // namespace

TEST_CASE("a phase name that comes again adds up in the stats", "[Parallel][stopwatch]") {
  Comm comm;
  Stopwatch clock(comm, "test");
  clock.phase("size");
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  clock.phase("fill");
  clock.phase("size");
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  clock.stop();
  REQUIRE(clock.phases().size() == 3);
  const std::string text = clock.to_json().dump();
  CHECK(occurrences(text, "\"size\"") == 1);
  CHECK(occurrences(text, "\"fill\"") == 1);
  // Both stretches of "size": at least 60 ms on every rank.
  const auto min_at = text.find("\"min\"", text.find("\"size\""));
  REQUIRE(min_at != std::string::npos);
  CHECK(std::stod(text.substr(text.find(':', min_at) + 1)) >= 0.06);
}

TEST_CASE("a phase keeps every rank's CPU seconds, and a rank waiting for the others holds none",
          "[Parallel][stopwatch]") {
  Comm comm;
  Stopwatch clock(comm, "test");
  // Rank 0 computes for 0.2 CPU seconds while the others wait for it as the fill's ranks do
  // (Comm::wait_for_all).
  clock.phase("work");
  if (comm.rank() == 0) {
    const double until = cpu_seconds() + 0.2;
    volatile double sink = 0;
    while (cpu_seconds() < until) sink = sink + 1;
  }
  comm.wait_for_all();
  clock.stop();
  const auto& cpu = clock.phases().back().cpu_seconds;
  REQUIRE(cpu.size() == static_cast<std::size_t>(comm.size()));
  CHECK(cpu[0] >= 0.2);
  for (int r = 1; r < comm.size(); ++r) CHECK(cpu[static_cast<std::size_t>(r)] < 0.25 * cpu[0]);
  CHECK(clock.to_json().dump().find("\"cpu_per_rank\"") != std::string::npos);
}
