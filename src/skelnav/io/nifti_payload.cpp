#include "skelnav/io/nifti_payload.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"

namespace skelnav {

namespace fs = std::filesystem;

namespace {

constexpr int32_t kNifti1HeaderBytes = 348, kNifti2HeaderBytes = 540;

template <class T>
T field(const unsigned char* header, size_t at, bool swap) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, header + at, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

// 1 or 2 for a single-file NIfTI-1 or NIfTI-2 header (its byte order in `swap`), 0 otherwise
// (a .hdr/.img pair, Analyze, not NIfTI).
int single_file_version(const unsigned char* header, size_t bytes_read, bool& swap) {
  if (bytes_read < static_cast<size_t>(kNifti1HeaderBytes)) return 0;
  swap = false;
  int32_t size = field<int32_t>(header, 0, false);
  if (size != kNifti1HeaderBytes && size != kNifti2HeaderBytes) {
    swap = true;
    size = field<int32_t>(header, 0, true);
  }
  if (size == kNifti1HeaderBytes && std::memcmp(header + 344, "n+1", 4) == 0) return 1;
  if (size == kNifti2HeaderBytes && bytes_read >= static_cast<size_t>(kNifti2HeaderBytes) &&
      std::memcmp(header + 4, "n+2", 4) == 0)
    return 2;
  return 0;
}

// What a single-file NIfTI header promises: the voxels start at `offset` and take `voxel_bytes`.
struct Payload {
  bool known = false;
  uint64_t offset = 0, voxel_bytes = 0;
};

Payload payload_of(const unsigned char* header, size_t bytes_read) {
  Payload p;
  bool swap = false;
  const int version = single_file_version(header, bytes_read, swap);
  if (version == 0) return p;
  const int32_t size = version == 1 ? kNifti1HeaderBytes : kNifti2HeaderBytes;
  int64_t dims[8] = {};
  int bits = 0;
  double offset = 0;
  if (version == 1) {
    for (int i = 0; i < 8; ++i) dims[i] = field<int16_t>(header, 40 + 2 * static_cast<size_t>(i), swap);
    bits = field<int16_t>(header, 72, swap);
    offset = field<float>(header, 108, swap);
  } else {
    bits = field<int16_t>(header, 14, swap);
    for (int i = 0; i < 8; ++i) dims[i] = field<int64_t>(header, 16 + 8 * static_cast<size_t>(i), swap);
    offset = static_cast<double>(field<int64_t>(header, 168, swap));
  }
  // Anything odd is left to ITK, which says what is wrong with the header.
  if (dims[0] < 1 || dims[0] > 7 || bits <= 0 || !(offset >= static_cast<double>(size)) || offset > 1e15) return p;
  uint64_t voxels = 1;
  for (int i = 1; i <= dims[0]; ++i) {
    if (dims[i] < 1 || voxels > (uint64_t{1} << 50) / static_cast<uint64_t>(dims[i])) return p;
    voxels *= static_cast<uint64_t>(dims[i]);
  }
  p.known = true;
  p.offset = static_cast<uint64_t>(offset);
  p.voxel_bytes = (voxels * static_cast<uint64_t>(bits) + 7) / 8;
  return p;
}

[[noreturn]] void throw_truncated(const fs::path& path, uint64_t bytes, const char* where, uint64_t expected) {
  throw InputError("cannot read " + path.string() + ": its voxel data is truncated (" + std::to_string(bytes) +
                   " bytes " + where + ", the header promises " + std::to_string(expected) +
                   "); the file is incomplete: copy or export it again");
}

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

void check_nifti_payload(const fs::path& path) {
  gzFile file = gzopen(path.c_str(), "rb");  // reads uncompressed files as they are
  if (file == nullptr) return;               // ITK says why it cannot open it
  std::array<unsigned char, static_cast<size_t>(kNifti2HeaderBytes)> header{};
  const int got = gzread(file, header.data(), static_cast<unsigned>(header.size()));
  const Payload p = payload_of(header.data(), got > 0 ? static_cast<size_t>(got) : 0);
  if (!p.known) {
    gzclose_r(file);
    return;
  }
  const uint64_t expected = p.offset + p.voxel_bytes;
  if (gzdirect(file)) {
    gzclose_r(file);
    std::error_code ec;
    const uintmax_t bytes = fs::file_size(path, ec);
    if (!ec && bytes < expected) throw_truncated(path, bytes, "in the file", expected);
    return;
  }
  // A cut gzip file ends in compressed data, not in a trailer holding the promised size (a
  // chance of 2^-32 that it does); only when the trailer disagrees is the stream read to its
  // end, which also accepts a file with bytes after the voxels or of several gzip members.
  if (trailer_size_is(path, expected)) {
    gzclose_r(file);
    return;
  }
  uint64_t total = static_cast<uint64_t>(got);
  std::vector<unsigned char> buffer(1 << 20);
  int n = 0;
  while ((n = gzread(file, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) total += static_cast<uint64_t>(n);
  int error = Z_OK;
  const char* message = gzerror(file, &error);
  const std::string what = message != nullptr ? message : "";
  const int closed = gzclose_r(file);
  if (n < 0 && error != Z_BUF_ERROR) {
    throw InputError("cannot read " + path.string() + ": its gzip stream is corrupt (" + what +
                     "); the file is damaged: copy or export it again");
  }
  if (n < 0 || closed == Z_BUF_ERROR || total < expected) throw_truncated(path, total, "after decompression", expected);
}

NiftiHeaderFixes nifti_header_fixes(const fs::path& path) {
  NiftiHeaderFixes fixes;
  gzFile file = gzopen(path.c_str(), "rb");
  if (file == nullptr) return fixes;
  std::array<unsigned char, static_cast<size_t>(kNifti2HeaderBytes)> header{};
  const int got = gzread(file, header.data(), static_cast<unsigned>(header.size()));
  gzclose_r(file);
  bool swap = false;
  const int version = single_file_version(header.data(), got > 0 ? static_cast<size_t>(got) : 0, swap);
  double slope = 1, inter = 0;
  int units = 0;
  if (version == 1) {
    slope = field<float>(header.data(), 112, swap);
    inter = field<float>(header.data(), 116, swap);
    units = header[123] & 0x07;
    for (int a = 0; a < 3; ++a) {
      const float d = field<float>(header.data(), 80 + 4 * static_cast<size_t>(a), swap);
      fixes.pixdim_missing[a] = !(d != 0) || std::isnan(d);
    }
  } else if (version == 2) {
    slope = field<double>(header.data(), 176, swap);
    inter = field<double>(header.data(), 184, swap);
    units = field<int32_t>(header.data(), 500, swap) & 0x07;
    for (int a = 0; a < 3; ++a) {
      const double d = field<double>(header.data(), 112 + 8 * static_cast<size_t>(a), swap);
      fixes.pixdim_missing[a] = !(d != 0) || std::isnan(d);
    }
  } else {
    return fixes;
  }
  constexpr int kMeter = 1, kMicron = 3;  // NIFTI_UNITS_*
  if (units == kMicron) fixes.origin_to_mm = 1e-3;
  if (units == kMeter) fixes.origin_to_mm = 1e3;
  if (slope == 0 && inter != 0 && std::isfinite(inter)) fixes.intercept_added = inter;
  return fixes;
}

}  // namespace skelnav
