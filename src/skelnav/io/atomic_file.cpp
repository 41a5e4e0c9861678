#include "skelnav/io/atomic_file.hpp"

#include <unistd.h>

#include <cctype>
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

std::string lowered_full_extension(const std::filesystem::path& path) {
  std::string ext = full_extension(path);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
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

void write_detached_atomically(const std::filesystem::path& path,
                               const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  write_file_atomically(path, [&](const fs::path& temporary_header) {
    const fs::path staging =
        parent / (".skelnav-staging-" + std::to_string(static_cast<long>(getpid())) + "-" + path.filename().string());
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    fs::create_directory(staging);
    try {
      const fs::path staged_header = staging / path.filename();
      write(staged_header);
      for (const auto& entry : fs::directory_iterator(staging)) {
        if (entry.path().filename() == path.filename()) continue;
        fs::rename(entry.path(), parent / entry.path().filename());
      }
      fs::rename(staged_header, temporary_header);
      fs::remove_all(staging, ignored);
    } catch (...) {
      fs::remove_all(staging, ignored);
      throw;
    }
  });
}

}  // namespace skelnav
