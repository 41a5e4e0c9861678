#pragma once
// Large arrays read at random positions (a region's box bits and their ranks, a search's
// copy of them) on transparent huge pages.
//
// Why: a region's arrays scale with its box, and a thin region in a large scan (a 17M-voxel
// tube in a 2048x2048x1536 box) has box arrays of hundreds of MB. A voxel's 26 neighbours lie
// in 9 rows up to a slice apart, so on 4 KB pages nearly every lookup misses the TLB; 2 MB
// pages cover the same array with 512 times fewer entries. Linux gives them to memory that asks
// (madvise MADV_HUGEPAGE) in its default mode ("madvise"); asked for before the first touch,
// the pages are huge from the start. Measured on that tube (skelnav skeleton --mask, the machine
// loaded): tree 65 -> 29 s, branches 8.8 -> 1.5 s.

#include <cstddef>
#include <vector>

namespace skelnav {

/// Asks for huge pages on the 2 MB-aligned part of [data, data + bytes); a no-op below 4 MB,
/// where the kernel does not support it, or where the memory is already in use (results
/// never depend on it).
void advise_huge_pages(const void* data, size_t bytes);

/// v.reserve(n), then advise_huge_pages on the new (untouched) storage: fill it afterwards
/// (assign, resize, push_back within n), so its pages are faulted in as huge pages.
template <class T>
void reserve_on_huge_pages(std::vector<T>& v, size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace skelnav
