// Progress: percent, samples per second and ETA on stderr, only when stderr is a terminal.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>

namespace relief {

class Progress {
 public:
  // enabled: the caller's wish (not --quiet); the bar still stays off unless stderr is a terminal.
  Progress(uint64_t total_samples, bool enabled);
  void add(uint64_t samples);  // thread-safe; prints at most ~5 times a second
  // A new total (adaptive sampling: the bound on the work left falls as pixels stop); between
  // passes, while no thread adds.
  void set_total(uint64_t total_samples) { total_.store(total_samples); }
  uint64_t done() const { return done_.load(); }
  void finish();

 private:
  void print(uint64_t done, bool final);
  std::atomic<uint64_t> total_;
  bool active_;
  std::atomic<uint64_t> done_{0};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace relief
