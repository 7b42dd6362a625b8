#include "relief/render/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace relief {

Progress::Progress(uint64_t total_samples, bool enabled)
    : total_(total_samples), active_(enabled && isatty(STDERR_FILENO)) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

void Progress::add(uint64_t samples) {
  uint64_t done = done_.fetch_add(samples) + samples;
  if (!active_) return;
  auto now = std::chrono::steady_clock::now();
  std::unique_lock lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || now - last_print_ < std::chrono::milliseconds(200)) return;
  last_print_ = now;
  print(done, false);
}

void Progress::finish() {
  if (!active_) return;
  std::lock_guard lock(mutex_);
  print(done_.load(), true);
}

void Progress::print(uint64_t done, bool final) {
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const uint64_t total = std::max(total_.load(), done);
  double rate = secs > 0 ? done / secs : 0;
  double eta = rate > 0 ? (total - done) / rate : 0;
  double pct = total ? 100.0 * done / total : 100.0;
  std::fprintf(stderr, "\r  %5.1f%%  %7.2f M samples/s  %s %5.1f s   ", pct, rate * 1e-6, final ? "took" : "ETA ",
               final ? secs : eta);
  if (final) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace relief
