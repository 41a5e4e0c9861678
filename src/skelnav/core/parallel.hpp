#pragma once
// parallel_for over an index range with OpenMP, honouring RunContext::threads.
// Each index must write only its own outputs, so results never depend on the
// thread count.

#include <cstdint>

#include "skelnav/core/run_context.hpp"

namespace skelnav {

template <class Fn>
void parallel_for(const RunContext& ctx, int64_t begin, int64_t end, Fn&& fn) {
  const int threads = ctx.thread_count();
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1)
  for (int64_t i = begin; i < end; ++i) fn(i);
}

}  // namespace skelnav
