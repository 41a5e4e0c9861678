#pragma once
// *.skel.json: the skeleton file every tool of ours reads and writes
// (format "skelnav-skeleton", version 1; docs/formats.md).

#include <filesystem>

#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

/// Writes atomically (no partial file on failure).
void write_skeleton_json(const Skeleton& skeleton, const std::filesystem::path& path);
/// Throws InputError naming the problem when the file is missing or not a valid skeleton.
Skeleton read_skeleton_json(const std::filesystem::path& path);

}  // namespace skelnav
