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
