#pragma once
// A RunContext for calls from Python that run with the GIL released: Ctrl-C cancels them.
// The thread that made the context (the caller's, which holds a Python thread state) checks
// Python's signals at each progress report, taking the GIL for that moment; any other thread
// (the workers of skeletonize_labels) reads the shared flag only. After the call, the caller
// (holding the GIL again) turns a Cancelled into the pending KeyboardInterrupt with
// rethrow_if_interrupted.

#include <atomic>
#include <memory>

#include "skelnav/core/run_context.hpp"

namespace skelnav::python {

struct CancelFlag {
  std::atomic<bool> cancelled{false};
};

/// threads: 0 all cores, 1 serial, N at most N (RunContext's meaning).
RunContext python_run_context(int threads, std::shared_ptr<CancelFlag> flag);

/// With the GIL held, on the calling thread: true when Python has a signal pending that raised
/// (KeyboardInterrupt is then set); sets the flag too.
bool check_python_signals(CancelFlag& flag);

/// With the GIL held: throws pybind11::error_already_set when a KeyboardInterrupt (or another
/// error raised by a signal handler) is pending, else a KeyboardInterrupt of our own.
[[noreturn]] void raise_cancelled();

}  // namespace skelnav::python
