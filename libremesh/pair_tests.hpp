#pragma once
// The intersection walk's exact tests of tet pairs, shared out over the ranks while the pairs
// are still being found. The walk's moved tets usually sit on one rank, whose expansions find
// every candidate pair of a round; tested only after the round's search, the other ranks waited
// through it, most of the walk. Here a rank with more than its
// share of the round's work sends batches of pairs, corners included, to ranks with less as soon
// as each batch is full, and those test them while it goes on searching. Where a pair is tested
// does not change its answer, so the walk finds the same on any rank count.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "comm.hpp"
#include "intersect.hpp"

namespace remesh {

struct PairOfTets {
  TetPoints a, b;
};

// Test cost of a pair against the search cost of the walk per pair it finds, both measured
// (docs/design.md).
constexpr double kSearchPerTest = 0.45;

// The tests of a walk's rounds. Every rank of `channel` starts each round with every rank's
// expected count of pairs in it (`loads`, the same vector everywhere), then add()s its own pairs
// in order, calls serve() now and then while it searches, and finish() at the end; finish()
// returns the answers in the order added. `channel` carries nothing else during a round (a
// PrivateComm). One object serves all rounds, so that its arrays keep their pages: a round's
// pairs take 192 bytes each, and a fresh array each round was faulted in from the kernel
// again.
class PairTests {
 public:
  explicit PairTests(const Comm& channel);
  ~PairTests();
  PairTests(const PairTests&) = delete;
  PairTests& operator=(const PairTests&) = delete;

  // A new round, after the last one's finish().
  void start(const std::vector<std::int64_t>& loads);

  void add(const TetPoints& a, const TetPoints& b);
  // Tests the batches that came from other ranks, takes in answers to those sent: never waits.
  void serve();
  // Collective: tests what this rank kept, serves the others until every rank is done. The
  // answers stay valid until the next start().
  const std::vector<std::uint8_t>& finish();
  // This round's pairs of this rank tested elsewhere, and pairs from elsewhere tested here.
  std::int64_t shipped() const { return shipped_pairs_; }
  std::int64_t served() const { return served_pairs_; }

 private:
  static constexpr std::size_t kBatch = 2048;
  struct Sent {
    MPI_Request request;
    std::vector<std::byte> bytes;
  };
  struct Shipment {
    std::size_t begin, end;  // this rank's pairs, answered by one rank in the order sent
  };
  void close_batch();
  void send(int to, int tag, std::vector<std::byte> bytes);
  bool take_message();  // one arrived message handled, or false if none had arrived
  void forget_completed_sends();

  const Comm& channel_;
  double ship_fraction_ = 0;        // of this rank's pairs, to be tested elsewhere
  std::vector<double> helper_room_;  // per rank: its share of this rank's shipments
  std::vector<std::int64_t> shipped_to_;
  std::vector<std::deque<Shipment>> awaiting_;  // per rank: shipments not yet answered
  std::vector<PairOfTets> pairs_;
  std::vector<std::uint8_t> overlap_;
  std::vector<Shipment> kept_;
  std::size_t batch_begin_ = 0;
  std::int64_t shipped_pairs_ = 0, served_pairs_ = 0;
  int ranks_done_ = 0;  // other ranks that have sent all their batches
  std::deque<Sent> sent_;
};

}  // namespace remesh
