#pragma once
// Freed memory kept for reuse, process-wide (glibc's malloc tuning).
//
// Why: by default glibc hands a freed buffer above 128 KB, and the freed top of its heaps, back to
// the kernel at once, so the next buffer of that size faults every page in again. A DICOM series
// allocates and frees buffers of 0.5-4 MB for every file; skeletonize_labels builds and frees the
// arrays of one region after another. From the first call on, buffers below 32 MB come from the
// heaps and freed memory up to 64 MB an arena is kept for reuse. This changes only speed (and
// how much freed memory the process keeps: at most 64 MB an arena).

namespace skelnav {

/// Sets the tuning above, once per process (later calls do nothing).
void keep_freed_memory_for_reuse();

}  // namespace skelnav
