// opj_get_num_cpus for the program (see the header).

#include "skelnav/io/openjpeg_threads.hpp"

#include <unistd.h>

#include <atomic>

namespace skelnav::detail {
namespace {

std::atomic<int> g_yielding{0};  // live OpenJpegYieldsToFileThreads that are active

}  // namespace

OpenJpegYieldsToFileThreads::OpenJpegYieldsToFileThreads(bool files_in_parallel) : active_(files_in_parallel) {
  if (active_) ++g_yielding;
}

OpenJpegYieldsToFileThreads::~OpenJpegYieldsToFileThreads() {
  if (active_) --g_yielding;
}

}  // namespace skelnav::detail

// OpenJPEG's opj_get_num_cpus (openjpeg.h), as the program's: the processors online, or 1 while
// a series' files decode in parallel.
extern "C" int opj_get_num_cpus(void) {
  if (skelnav::detail::g_yielding.load() > 0) return 1;
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  return online < 1 ? 1 : static_cast<int>(online);
}
