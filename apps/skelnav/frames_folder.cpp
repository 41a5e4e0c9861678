#include "frames_folder.hpp"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <system_error>
#include <vector>

namespace skelnav::cli {

namespace fs = std::filesystem;

std::string frame_file_name(size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05zu.png", i);
  return name;
}

bool is_frame_file_name(const std::string& name) {
  const std::string prefix = "frame_", suffix = ".png";
  if (name.size() < prefix.size() + 5 + suffix.size()) return false;
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  for (size_t c = prefix.size(); c < name.size() - suffix.size(); ++c)
    if (!std::isdigit(static_cast<unsigned char>(name[c]))) return false;
  return true;
}

void write_frames_folder(const fs::path& folder, size_t count, const std::function<Image(size_t)>& frame) {
  const fs::path parent = folder.has_parent_path() ? folder.parent_path() : fs::path(".");
  std::string hidden = ".";  // (appended step by step: GCC 12 warns falsely on "." + string)
  hidden += folder.filename().string();
  hidden += ".partial-" + std::to_string(getpid());
  const fs::path staging = parent / hidden;
  fs::create_directory(staging);
  try {
    for (size_t i = 0; i < count; ++i) write_png(frame(i), staging / frame_file_name(i));
    if (!fs::exists(folder)) {
      fs::rename(staging, folder);
      return;
    }
    std::vector<fs::path> old_frames;
    for (const auto& entry : fs::directory_iterator(folder))
      if (is_frame_file_name(entry.path().filename().string())) old_frames.push_back(entry.path());
    for (const fs::path& p : old_frames) fs::remove(p);
    for (size_t i = 0; i < count; ++i) fs::rename(staging / frame_file_name(i), folder / frame_file_name(i));
    fs::remove(staging);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
}

}  // namespace skelnav::cli
