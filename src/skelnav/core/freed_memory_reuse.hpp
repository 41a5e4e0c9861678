#pragma once
// Freed memory kept for reuse, process-wide (glibc's malloc tuning).
//
// Why: by default glibc hands a freed buffer above 128 KB (later: above the largest freed so far,
// at most 32 MB), and the freed top of its heaps, back to the kernel at once, so the next buffer
// of that size faults every page in again. A scan is read in slabs of 16 MB of floats, a DICOM
// series allocates and frees buffers of 0.5-4 MB for every file, and skeletonize_labels builds
// and frees the arrays of one region after another. From the first call on, buffers below 32 MB
// come from the heaps and freed memory up to 64 MB an arena is kept for reuse. This changes only
// speed, and how much freed memory the process keeps (at most 64 MB an arena). The skelnav
// command sets it at its start: `skeleton colon.nii --auto-lumen` on the paper-scale phantom
// 1.33 -> 1.11 s, peak 123 -> 164 MB; the big tube of bench/big_tube_mask.py 11.9 -> 11.2 s,
// 638 -> 668 MB (three runs each, /usr/bin/time).

namespace skelnav {

/// Sets the tuning above, once per process (later calls do nothing).
void keep_freed_memory_for_reuse();

}  // namespace skelnav
