#pragma once
// How many threads a rank runs: the cores of its node (the ranks that share its memory) that
// those ranks may run on, shared out by the work each of them has. A rank done with its own
// work waits without holding its core (Comm::wait_for_all), so a rank with most of the node's
// work can use the others' cores; ranks bound to one core each get one thread. And the loops
// that run on those threads.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <thread>
#include <vector>

#include "comm.hpp"

namespace remesh {

// The cores this process may run on (its affinity mask), at least 1.
int own_cores();

// Collective over `comm`: threads for this rank's `work` (any unit, >= 0): the number of
// cores in the union of its node's ranks' affinity masks, times its share of the node's work,
// rounded, at least 1 and at most own_cores(); 1 for a rank without work.
int threads_for_work(const Comm& comm, std::int64_t work);

// A loop over [0, n) in blocks of kBlock consecutive items (the last one shorter), the blocks
// shared out in runs among up to `threads` threads, the first run on the calling thread.
// The blocks do not depend on `threads`, so partial results kept per block and combined in
// block order are the same on any number of threads (sums of doubles included). A block is
// large enough that the threads pay for their start (tens of microseconds): a small hole's
// loops stay on the calling thread.
constexpr std::size_t kBlock = 16384;
inline std::size_t block_count(std::size_t n) { return (n + kBlock - 1) / kBlock; }

// Calls body(begin, end, block) for every block; a block writes only what is its own (its
// items, or its partial result). The first exception, if any, is rethrown once every thread
// has ended.
template <class Body>
void parallel_for(int threads, std::size_t n, Body&& body) {
  const std::size_t blocks = block_count(n);
  const std::size_t runs = std::clamp<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), 1,
                                                   std::max<std::size_t>(blocks, 1));
  std::vector<std::exception_ptr> errors(runs);
  auto run = [&](std::size_t r) {
    try {
      for (std::size_t b = blocks * r / runs; b < blocks * (r + 1) / runs; ++b)
        body(b * kBlock, std::min(n, (b + 1) * kBlock), b);
    } catch (...) {
      errors[r] = std::current_exception();
    }
  };
  {
    std::vector<std::jthread> others;
    for (std::size_t r = 1; r < runs; ++r) others.emplace_back(run, r);
    run(0);
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// parallel_for where each block makes a partial result, from a copy of `empty`, by
// body(begin, end, part); the parts are combined in block order, combine(all, part), starting
// from `empty`: the same result on any number of threads.
template <class Part, class Body, class Combine>
Part parallel_reduce(int threads, std::size_t n, const Part& empty, Body&& body, Combine&& combine) {
  std::vector<Part> parts(block_count(n), empty);
  parallel_for(threads, n,
               [&](std::size_t begin, std::size_t end, std::size_t block) { body(begin, end, parts[block]); });
  Part all = empty;
  for (const auto& part : parts) combine(all, part);
  return all;
}

}  // namespace remesh
