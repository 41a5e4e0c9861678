#include "skelnav/core/run_context.hpp"

#include <algorithm>
#include <thread>

#include "skelnav/core/error.hpp"

namespace skelnav {

int RunContext::thread_count() const {
  if (threads > 0) return threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

void RunContext::report(std::string_view stage, double fraction) const {
  if (progress && !progress(stage, fraction)) throw Cancelled();
}

}  // namespace skelnav
