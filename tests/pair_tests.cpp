#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "pair_tests.hpp"

using namespace remesh;

namespace {

// Pairs of small random tets in a unit box, each near the other: about half of them overlap.
std::vector<PairOfTets> random_pairs(std::size_t count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> where(0, 1), corner(-0.08, 0.08);
  std::vector<PairOfTets> pairs(count);
  for (auto& pair : pairs) {
    const Point centre{where(random), where(random), where(random)};
    for (auto* tet : {&pair.a, &pair.b})
      for (auto& p : *tet)
        for (int k = 0; k < 3; ++k) p[k] = centre[k] + corner(random);
  }
  return pairs;
}

}  // namespace

TEST_CASE("shared pair tests answer as tested here, whoever has the pairs", "[Parallel][pair_tests]") {
  Comm comm;
  const PrivateComm channel(comm);
  const auto pairs = random_pairs(20000, 3);
  std::vector<std::uint8_t> expected;
  for (const auto& pair : pairs) expected.push_back(tets_overlap(pair.a, pair.b) ? 1 : 0);
  REQUIRE(std::count(expected.begin(), expected.end(), 1) > 100);

  // All pairs on one rank, the others with none: most are tested elsewhere. One object for
  // all the rounds, as the walk uses it.
  PairTests tests(channel.comm());
  for (int holder = 0; holder < comm.size(); ++holder) {
    std::vector<std::int64_t> loads(comm.size(), 0);
    loads[holder] = static_cast<std::int64_t>(pairs.size());
    tests.start(loads);
    if (comm.rank() == holder)
      for (std::size_t k = 0; k < pairs.size(); ++k) {
        tests.add(pairs[k].a, pairs[k].b);
        if (k % 1000 == 0) tests.serve();
      }
    const auto& answers = tests.finish();
    if (comm.rank() == holder) {
      CHECK(answers == expected);
      if (comm.size() > 1) CHECK(tests.shipped() > static_cast<std::int64_t>(pairs.size()) / 2);
    } else {
      CHECK(answers.empty());
      CHECK(tests.served() > 0);
    }
    CHECK(comm.sum(tests.served()) == comm.sum(tests.shipped()));
  }

  // Every rank with pairs, unequal loads: each gets its own answers back.
  const std::size_t mine = 3000 * static_cast<std::size_t>(comm.rank() + 1);
  const auto own = random_pairs(mine, 17 + static_cast<unsigned>(comm.rank()));
  tests.start([&] {
    std::vector<std::int64_t> loads;
    for (int r = 0; r < comm.size(); ++r) loads.push_back(3000 * (r + 1));
    return loads;
  }());
  for (const auto& pair : own) tests.add(pair.a, pair.b);
  const auto& answers = tests.finish();
  REQUIRE(answers.size() == own.size());
  std::size_t wrong = 0;
  for (std::size_t k = 0; k < own.size(); ++k) wrong += answers[k] != (tets_overlap(own[k].a, own[k].b) ? 1 : 0);
  CHECK(wrong == 0);
  if (comm.size() > 1) CHECK(comm.sum(tests.shipped()) > 0);
  CHECK(comm.sum(tests.served()) == comm.sum(tests.shipped()));
}
