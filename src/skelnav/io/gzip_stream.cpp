#include "skelnav/io/gzip_stream.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <zlib.h>

#include <fstream>
#include <vector>

namespace skelnav {

namespace fs = std::filesystem;

namespace {

// The gzip trailer's last field: the uncompressed size modulo 2^32 (RFC 1952).
bool trailer_size_is(const fs::path& path, uint64_t expected) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(-4, std::ios::end);
  unsigned char b[4];
  if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
  const uint32_t size_mod = static_cast<uint32_t>(b[0]) | static_cast<uint32_t>(b[1]) << 8 |
                            static_cast<uint32_t>(b[2]) << 16 | static_cast<uint32_t>(b[3]) << 24;
  return size_mod == static_cast<uint32_t>(expected);
}

}  // namespace

GzipStreamBytes gzip_stream_bytes(const fs::path& path, uint64_t offset, uint64_t expected) {
  GzipStreamBytes result;
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0 || ::lseek(fd, static_cast<off_t>(offset), SEEK_SET) < 0) {
    if (fd >= 0) ::close(fd);
    result.corrupt = true;
    result.error = "cannot open it";
    return result;
  }
  gzFile file = gzdopen(fd, "rb");  // owns fd from here
  if (file == nullptr) {
    ::close(fd);
    result.corrupt = true;
    result.error = "cannot open it";
    return result;
  }
  std::vector<unsigned char> buffer(1 << 20);
  int n = gzread(file, buffer.data(), 2);  // gzdirect is known after the first read
  if (n > 0 && gzdirect(file)) {
    gzclose_r(file);
    result.corrupt = true;
    result.error = "not gzip data";
    return result;
  }
  // A stream whose trailer holds the promised size is taken as whole (see the header).
  if (n > 0 && trailer_size_is(path, expected)) {
    gzclose_r(file);
    result.bytes = expected;
    return result;
  }
  uint64_t total = n > 0 ? static_cast<uint64_t>(n) : 0;
  while (n > 0 && (n = gzread(file, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0)
    total += static_cast<uint64_t>(n);
  int error = Z_OK;
  const char* message = gzerror(file, &error);
  result.error = message != nullptr ? message : "";
  if (result.error.rfind("<fd:", 0) == 0 && result.error.find(": ") != std::string::npos)
    result.error.erase(0, result.error.find(": ") + 2);  // zlib names the stream by its descriptor
  const int closed = gzclose_r(file);
  result.bytes = total;
  if (n < 0 && error != Z_BUF_ERROR) {
    result.corrupt = true;
  } else if (n < 0 || closed == Z_BUF_ERROR) {
    result.cut = true;  // zlib: "unexpected end of file"
  }
  return result;
}

}  // namespace skelnav
