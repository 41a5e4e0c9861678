#pragma once
// Threads, progress and cancellation travel together in one small argument, with a
// serial-safe default. Algorithms check progress once per slab, not per voxel.

#include <functional>
#include <string_view>

namespace skelnav {

struct RunContext {
  /// 0: all cores; 1: serial; N: at most N threads.
  int threads = 0;
  /// Called with a stage name and its completed fraction in [0, 1]; return false to cancel.
  std::function<bool(std::string_view stage, double fraction)> progress;

  /// The thread count to use (resolves 0 to the number of cores).
  int thread_count() const;
  /// Reports progress; throws Cancelled when the callback asks to stop.
  void report(std::string_view stage, double fraction) const;
};

}  // namespace skelnav
