#include "fuzz_target.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

namespace skelnav::fuzz {

bool show_refusals() {
  static const bool show = std::getenv("SKELNAV_FUZZ_SHOW_REFUSALS") != nullptr;
  return show;
}

std::filesystem::path fresh_scratch_dir() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("skelnav-fuzz-" + std::to_string(static_cast<long>(getpid())));
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  fs::create_directories(dir);
  return dir;
}

std::filesystem::path write_file(const std::filesystem::path& dir, const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = dir / name;
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::pair<std::string_view, std::string_view> split_header_and_data(const uint8_t* data, size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const size_t at = all.find(kDataSeparator);
  if (at == std::string_view::npos) return {all, {}};
  return {all.substr(0, at), all.substr(at + kDataSeparator.size())};
}

std::string data_file_named_in(std::string_view header, std::string_view key, char separator) {
  size_t at = 0;
  while ((at = header.find(key, at)) != std::string_view::npos) {
    if (at == 0 || header[at - 1] == '\n') {
      size_t begin = header.find(separator, at + key.size());
      const size_t end = header.find('\n', at);
      if (begin != std::string_view::npos && begin < end) {
        std::string value(header.substr(begin + 1, end == std::string_view::npos ? end : end - begin - 1));
        while (!value.empty() && (value.front() == ' ' || value.front() == '\t')) value.erase(value.begin());
        while (!value.empty() && (value.back() == ' ' || value.back() == '\r')) value.pop_back();
        if (!value.empty() && value.find('/') == std::string::npos && value != "." && value != "..") return value;
      }
    }
    at += key.size();
  }
  return {};
}

}  // namespace skelnav::fuzz
