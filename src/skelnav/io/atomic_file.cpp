#include "skelnav/io/atomic_file.hpp"

#include <unistd.h>

#include <string>
#include <system_error>

#include "skelnav/core/error.hpp"

namespace skelnav {

std::string full_extension(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  for (const char* compound : {".nii.gz", ".skel.json", ".mrk.json", ".poses.json"}) {
    const std::string c = compound;
    if (name.size() > c.size() && name.compare(name.size() - c.size(), c.size(), c) == 0) return c;
  }
  return path.extension().string();
}

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  const std::string ext = full_extension(path);
  const std::string name = path.filename().string();
  const std::string stem = name.substr(0, name.size() - ext.size());
  const fs::path temporary =
      path.parent_path() / ("." + stem + ".partial-" + std::to_string(static_cast<long>(getpid())) + ext);
  try {
    write(temporary);
    fs::rename(temporary, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

}  // namespace skelnav
