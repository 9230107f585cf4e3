#include "pair_tests.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <numeric>
#include <thread>

namespace remesh {

namespace {
constexpr int kBatchTag = 1;   // pairs to test; an empty one: the sender has no more this round
constexpr int kAnswerTag = 2;  // one byte per pair of a batch, in its order
}  // namespace

PairTests::PairTests(const Comm& channel) : channel_(channel), awaiting_(channel.size()) {}

void PairTests::start(const std::vector<std::int64_t>& loads) {
  ship_fraction_ = 0;
  helper_room_.assign(channel_.size(), 0.0);
  shipped_to_.assign(channel_.size(), 0);
  pairs_.clear();
  overlap_.clear();
  kept_.clear();
  batch_begin_ = 0;
  shipped_pairs_ = served_pairs_ = 0;
  ranks_done_ = 0;
  const int ranks = channel_.size(), me = channel_.rank();
  const double total = static_cast<double>(std::accumulate(loads.begin(), loads.end(), std::int64_t{0}));
  if (ranks == 1 || total == 0) return;
  // Every rank's work in tests: its search (kSearchPerTest per pair it finds) and the tests it
  // keeps. A rank above the mean keeps what fills it up to the mean and ships the rest; the
  // ranks below have the room that is left, and take shipments in proportion to it.
  const double mean = (1 + kSearchPerTest) * total / ranks;
  double room = 0;
  for (int r = 0; r < ranks; ++r) {
    const double search = kSearchPerTest * static_cast<double>(loads[r]);
    if (r != me) helper_room_[r] = std::max(0.0, mean - search - static_cast<double>(loads[r]));
    room += helper_room_[r];
  }
  const double mine = static_cast<double>(loads[me]);
  if (mine > 0 && room > 0) {
    const double kept = std::clamp(mean - kSearchPerTest * mine, 0.0, mine);
    ship_fraction_ = (mine - kept) / mine;
  }
}

PairTests::~PairTests() {
  for (auto& s : sent_) MPI_Wait(&s.request, MPI_STATUS_IGNORE);
}

void PairTests::add(const TetPoints& a, const TetPoints& b) {
  pairs_.push_back({a, b});
  if (pairs_.size() - batch_begin_ == kBatch) close_batch();
}

void PairTests::close_batch() {
  const std::size_t begin = batch_begin_, end = pairs_.size();
  if (begin == end) return;
  batch_begin_ = end;
  overlap_.resize(end, 0);
  const auto length = static_cast<std::int64_t>(end - begin);
  // Shipped while the shipments stay within this rank's fraction of its pairs so far, each to
  // the rank with the most room left for it.
  int to = -1;
  if (static_cast<double>(shipped_pairs_ + length) <= ship_fraction_ * static_cast<double>(end) + 0.5 * length)
    for (int r = 0; r < channel_.size(); ++r)
      if (helper_room_[r] > 0 &&
          (to < 0 || static_cast<double>(shipped_to_[r]) / helper_room_[r] <
                         static_cast<double>(shipped_to_[to]) / helper_room_[to]))
        to = r;
  if (to < 0) {
    kept_.push_back({begin, end});
    return;
  }
  std::vector<std::byte> bytes(static_cast<std::size_t>(length) * sizeof(PairOfTets));
  std::memcpy(bytes.data(), pairs_.data() + begin, bytes.size());
  send(to, kBatchTag, std::move(bytes));
  awaiting_[to].push_back({begin, end});
  shipped_to_[to] += length;
  shipped_pairs_ += length;
}

void PairTests::send(int to, int tag, std::vector<std::byte> bytes) {
  Sent& s = sent_.emplace_back(Sent{MPI_REQUEST_NULL, std::move(bytes)});
  MPI_Isend(s.bytes.data(), static_cast<int>(s.bytes.size()), MPI_BYTE, to, tag, channel_.raw(), &s.request);
}

bool PairTests::take_message() {
  int arrived = 0;
  MPI_Status status;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, channel_.raw(), &arrived, &status);
  if (!arrived) return false;
  int bytes = 0;
  MPI_Get_count(&status, MPI_BYTE, &bytes);
  const int from = status.MPI_SOURCE;
  if (status.MPI_TAG == kBatchTag) {
    std::vector<PairOfTets> batch(static_cast<std::size_t>(bytes) / sizeof(PairOfTets));
    MPI_Recv(batch.data(), bytes, MPI_BYTE, from, kBatchTag, channel_.raw(), MPI_STATUS_IGNORE);
    if (batch.empty()) {
      ++ranks_done_;
      return true;
    }
    std::vector<std::byte> answers(batch.size());
    for (std::size_t k = 0; k < batch.size(); ++k)
      answers[k] = std::byte{tets_overlap(batch[k].a, batch[k].b) ? std::uint8_t{1} : std::uint8_t{0}};
    served_pairs_ += static_cast<std::int64_t>(batch.size());
    send(from, kAnswerTag, std::move(answers));
    return true;
  }
  std::vector<std::uint8_t> answers(static_cast<std::size_t>(bytes));
  MPI_Recv(answers.data(), bytes, MPI_BYTE, from, kAnswerTag, channel_.raw(), MPI_STATUS_IGNORE);
  if (awaiting_[from].empty() || awaiting_[from].front().end - awaiting_[from].front().begin != answers.size())
    throw Error("internal: rank " + std::to_string(from) + " answered pairs it was not sent");
  const Shipment s = awaiting_[from].front();
  awaiting_[from].pop_front();
  std::copy(answers.begin(), answers.end(), overlap_.begin() + static_cast<std::ptrdiff_t>(s.begin));
  return true;
}

void PairTests::forget_completed_sends() {
  while (!sent_.empty()) {
    int done = 0;
    MPI_Test(&sent_.front().request, &done, MPI_STATUS_IGNORE);
    if (!done) return;
    sent_.pop_front();
  }
}

void PairTests::serve() {
  while (take_message()) {
  }
  forget_completed_sends();
}

const std::vector<std::uint8_t>& PairTests::finish() {
  close_batch();
  for (int r = 0; r < channel_.size(); ++r)
    if (r != channel_.rank()) send(r, kBatchTag, {});
  constexpr std::size_t kServeEvery = 256;  // pairs tested here between looks at the others' batches
  for (const auto& batch : kept_)
    for (std::size_t k = batch.begin; k < batch.end; ++k) {
      overlap_[k] = tets_overlap(pairs_[k].a, pairs_[k].b) ? 1 : 0;
      if ((k - batch.begin) % kServeEvery == kServeEvery - 1) serve();
    }
  auto answers_due = [&] {
    return std::any_of(awaiting_.begin(), awaiting_.end(), [](const auto& due) { return !due.empty(); });
  };
  for (int idle = 0; ranks_done_ < channel_.size() - 1 || answers_due();) {
    if (take_message()) {
      idle = 0;
      continue;
    }
    forget_completed_sends();
    // Spin briefly, then sleep between looks: with more ranks than cores, a spinning rank would
    // take the core of the one whose batches it waits for.
    if (++idle > 1000) std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  for (auto& s : sent_) MPI_Wait(&s.request, MPI_STATUS_IGNORE);
  sent_.clear();
  return overlap_;
}

}  // namespace remesh
