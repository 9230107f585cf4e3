#include "stopwatch.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

namespace remesh {

std::int64_t peak_rss_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<std::int64_t>(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
}

std::int64_t current_rss_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::int64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::int64_t>(::sysconf(_SC_PAGESIZE));
}

Stopwatch::Stopwatch(const Comm& comm, std::string tool) : comm_(comm), tool_(std::move(tool)) {}

void Stopwatch::phase(const std::string& name) {
  stop();
  running_ = name;
  started_ = Clock::now();
}

void Stopwatch::stop() {
  if (running_.empty()) return;
  const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  Phase p{running_, comm_.min(seconds), comm_.max(seconds)};
  if (comm_.rank() == 0)
    std::printf("%s: %-12s %8.3f s  (ranks %.3f-%.3f)\n", tool_.c_str(), p.name.c_str(), p.max_seconds,
                p.min_seconds, p.max_seconds);
  std::fflush(stdout);
  phases_.push_back(p);
  running_.clear();
}

double Stopwatch::elapsed() const { return std::chrono::duration<double>(Clock::now() - created_).count(); }

Json Stopwatch::to_json() const {
  Json out;
  // A name that comes again (the cycle's mark and fill both have a "size") adds up: the JSON
  // had kept the last one only.
  std::vector<Phase> totals;
  for (const auto& p : phases_) {
    auto same = std::find_if(totals.begin(), totals.end(), [&](const Phase& q) { return q.name == p.name; });
    if (same == totals.end()) {
      totals.push_back(p);
    } else {
      same->min_seconds += p.min_seconds;
      same->max_seconds += p.max_seconds;
    }
  }
  for (const auto& p : totals) {
    out[p.name]["min"] = p.min_seconds;
    out[p.name]["max"] = p.max_seconds;
  }
  return out;
}

}  // namespace remesh
