#pragma once
// The scan targets' common step: what `skelnav info` reads of a file (its header), then what
// every other command reads (the voxels), each guarded.
#include <filesystem>

#include "fuzz_target.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"

namespace skelnav::fuzz {

inline int read_like_a_user(const std::filesystem::path& path) {
  guarded([&] { read_image_info(path); });
  return guarded([&] { read_scan(path); });
}

}  // namespace skelnav::fuzz
