#pragma once
// Per-phase wall time; each phase ends collectively and reports min and max over ranks, so
// the slowest rank, not rank 0's view, is what gets printed. Each phase also keeps every
// rank's CPU seconds (all its threads): a rank that waited for the others without holding a
// core shows less CPU than wall time, one that spun shows as much.
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "comm.hpp"
#include "json.hpp"

namespace remesh {

// This process's peak resident memory so far (getrusage), and its current resident memory.
std::int64_t peak_rss_bytes();
std::int64_t current_rss_bytes();
// This process's CPU seconds so far, user and system, all threads.
double cpu_seconds();

class Stopwatch {
 public:
  struct Phase {
    std::string name;
    double min_seconds = 0;
    double max_seconds = 0;
    std::vector<double> cpu_seconds;  // per rank
  };

  Stopwatch(const Comm& comm, std::string tool);
  // Ends the running phase (collective) and starts the next.
  void phase(const std::string& name);
  // Ends the running phase (collective).
  void stop();
  double elapsed() const;  // seconds since construction, this rank
  const std::vector<Phase>& phases() const { return phases_; }
  Json to_json() const;

 private:
  using Clock = std::chrono::steady_clock;
  const Comm& comm_;
  std::string tool_;
  Clock::time_point created_ = Clock::now(), started_ = created_;
  double cpu_started_ = 0;
  std::string running_;
  std::vector<Phase> phases_;
};

}  // namespace remesh
