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

double cpu_seconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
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
  cpu_started_ = cpu_seconds();
}

void Stopwatch::stop() {
  if (running_.empty()) return;
  const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
  const auto cpu_us = comm_.allgather(static_cast<std::int64_t>(1e6 * (cpu_seconds() - cpu_started_)));
  Phase p{running_, comm_.min(seconds), comm_.max(seconds), {}};
  for (auto us : cpu_us) p.cpu_seconds.push_back(1e-6 * static_cast<double>(us));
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
      for (std::size_t r = 0; r < p.cpu_seconds.size(); ++r) same->cpu_seconds[r] += p.cpu_seconds[r];
    }
  }
  for (const auto& p : totals) {
    out[p.name]["min"] = p.min_seconds;
    out[p.name]["max"] = p.max_seconds;
    out[p.name]["cpu_per_rank"] = p.cpu_seconds;
  }
  return out;
}

}  // namespace remesh
