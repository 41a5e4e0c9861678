#include "skelnav/core/freed_memory_reuse.hpp"

#include <malloc.h>  // mallopt (glibc)

namespace skelnav {

void keep_freed_memory_for_reuse() {
  static const bool done = [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 64 << 20);
    return true;
  }();
  (void)done;
}

}  // namespace skelnav
