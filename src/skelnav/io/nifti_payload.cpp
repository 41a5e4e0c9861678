#include "skelnav/io/nifti_payload.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/gzip_stream.hpp"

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
  int datatype = 0;              // NIfTI's code (16: float32, 64: float64, ...)
  uint64_t volume_voxels = 0;    // of the first 3-D volume (dims 1..3)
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
    p.datatype = field<int16_t>(header, 70, swap);
    bits = field<int16_t>(header, 72, swap);
    offset = field<float>(header, 108, swap);
  } else {
    p.datatype = field<int16_t>(header, 12, swap);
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
    if (i == std::min<int64_t>(3, dims[0])) p.volume_voxels = voxels;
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

// The first bytes of a file (decompressed when gzip), with the single-file NIfTI version they
// show (0: none) and whether its byte order is swapped.
struct HeaderBytes {
  std::array<unsigned char, static_cast<size_t>(kNifti2HeaderBytes)> bytes{};
  int version = 0;
  bool swap = false;
};

HeaderBytes read_header_bytes(const fs::path& path) {
  HeaderBytes h;
  gzFile file = gzopen(path.c_str(), "rb");  // reads uncompressed files as they are
  if (file == nullptr) return h;
  const int got = gzread(file, h.bytes.data(), static_cast<unsigned>(h.bytes.size()));
  gzclose_r(file);
  h.version = single_file_version(h.bytes.data(), got > 0 ? static_cast<size_t>(got) : 0, h.swap);
  return h;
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
  gzclose_r(file);
  const GzipStreamBytes stream = gzip_stream_bytes(path, 0, expected);
  if (stream.corrupt) {
    throw InputError("cannot read " + path.string() + ": its gzip stream is corrupt (" + stream.error +
                     "); the file is damaged: copy or export it again");
  }
  if (stream.cut || stream.bytes < expected) throw_truncated(path, stream.bytes, "after decompression", expected);
}

NiftiHeaderFixes nifti_header_fixes(const fs::path& path) {
  NiftiHeaderFixes fixes;
  const HeaderBytes h = read_header_bytes(path);
  const unsigned char* header = h.bytes.data();
  const bool swap = h.swap;
  const int version = h.version;
  double slope = 1, inter = 0;
  int units = 0;
  if (version == 1) {
    slope = field<float>(header, 112, swap);
    inter = field<float>(header, 116, swap);
    units = header[123] & 0x07;
    for (int a = 0; a < 3; ++a) {
      const float d = field<float>(header, 80 + 4 * static_cast<size_t>(a), swap);
      fixes.pixdim_missing[a] = !(d != 0) || std::isnan(d);
    }
  } else if (version == 2) {
    slope = field<double>(header, 176, swap);
    inter = field<double>(header, 184, swap);
    units = field<int32_t>(header, 500, swap) & 0x07;
    for (int a = 0; a < 3; ++a) {
      const double d = field<double>(header, 112 + 8 * static_cast<size_t>(a), swap);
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

std::vector<int64_t> nifti_non_finite_voxels(const fs::path& path) {
  std::vector<int64_t> found;
  const HeaderBytes h = read_header_bytes(path);
  if (h.version == 0) return found;
  const Payload p = payload_of(h.bytes.data(), h.bytes.size());
  constexpr int kFloat32 = 16, kFloat64 = 64;
  if (!p.known || (p.datatype != kFloat32 && p.datatype != kFloat64)) return found;
  const int64_t voxels = static_cast<int64_t>(p.volume_voxels);
  const size_t width = p.datatype == kFloat32 ? 4 : 8;
  gzFile file = gzopen(path.c_str(), "rb");  // reads uncompressed files as they are
  if (file == nullptr) return found;
  gzbuffer(file, 1 << 20);
  if (gzseek(file, static_cast<z_off_t>(p.offset), SEEK_SET) < 0) {
    gzclose_r(file);
    return found;
  }
  std::vector<unsigned char> chunk(width << 16);
  for (int64_t first = 0; first < voxels;) {
    const int64_t count = std::min<int64_t>(voxels - first, 1 << 16);
    const int got = gzread(file, chunk.data(), static_cast<unsigned>(static_cast<size_t>(count) * width));
    if (got < static_cast<int>(static_cast<size_t>(count) * width)) break;  // (check_nifti_payload says so)
    for (int64_t v = 0; v < count; ++v) {
      const size_t at = static_cast<size_t>(v) * width;
      const double value = width == 4 ? field<float>(chunk.data(), at, h.swap) : field<double>(chunk.data(), at, h.swap);
      if (!std::isfinite(value)) found.push_back(first + v);
    }
    first += count;
  }
  gzclose_r(file);
  return found;
}

std::string nifti_sform_problem(const fs::path& path) {
  const HeaderBytes h = read_header_bytes(path);
  const unsigned char* header = h.bytes.data();
  const bool swap = h.swap;
  const int version = h.version;
  int qform_code = 0, sform_code = 0;
  double srow[3][3] = {}, pixdim[3] = {};
  if (version == 1) {
    qform_code = field<int16_t>(header, 252, swap);
    sform_code = field<int16_t>(header, 254, swap);
    for (size_t r = 0; r < 3; ++r)
      for (size_t c = 0; c < 3; ++c) srow[r][c] = field<float>(header, 280 + 16 * r + 4 * c, swap);
    for (size_t a = 0; a < 3; ++a) pixdim[a] = field<float>(header, 80 + 4 * a, swap);
  } else if (version == 2) {
    qform_code = field<int32_t>(header, 344, swap);
    sform_code = field<int32_t>(header, 348, swap);
    for (size_t r = 0; r < 3; ++r)
      for (size_t c = 0; c < 3; ++c) srow[r][c] = field<double>(header, 400 + 32 * r + 8 * c, swap);
    for (size_t a = 0; a < 3; ++a) pixdim[a] = field<double>(header, 112 + 8 * a, swap);
  }
  if (version == 0 || qform_code != 0 || sform_code <= 0) return "";
  // Column c of the sform's 3x3 part is index axis c in mm.
  double length_mm[3];
  for (size_t c = 0; c < 3; ++c)
    length_mm[c] = std::sqrt(srow[0][c] * srow[0][c] + srow[1][c] * srow[1][c] + srow[2][c] * srow[2][c]);
  const std::string what = path.string() + " has no qform (qform_code 0) and its sform (sform_code " +
                           std::to_string(sform_code) + ") ";
  const std::string fix =
      "; ITK (and skelnav) take only a rotation with pixdim's spacings: resample the image onto a grid with "
      "perpendicular axes, or save it with an orthogonal qform (qform_code > 0)";
  for (size_t i = 0; i < 3; ++i) {
    if (!(length_mm[i] > 0)) return what + "gives index axis " + std::to_string(i) + " a zero length" + fix;
  }
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = i + 1; j < 3; ++j) {
      double cos = 0;
      for (size_t r = 0; r < 3; ++r) cos += srow[r][i] * srow[r][j];
      cos /= length_mm[i] * length_mm[j];
      const double angle_deg = std::acos(std::clamp(cos, -1.0, 1.0)) * 180.0 / M_PI;
      if (std::abs(angle_deg - 90) > 1e-3)
        return what + "has axes that are not perpendicular: index axes " + std::to_string(i) + " and " +
               std::to_string(j) + " meet at " + number_text(angle_deg) + " degrees, a sheared grid" + fix;
    }
  for (size_t a = 0; a < 3; ++a)
    if (std::abs(length_mm[a] - std::abs(pixdim[a])) > 1e-4 * std::max(1.0, length_mm[a]))
      return what + "gives index axis " + std::to_string(a) + " a length of " + number_text(length_mm[a]) +
             " mm where pixdim[" + std::to_string(a + 1) + "] is " + number_text(pixdim[a]) +
             " mm; ITK (and skelnav) take only a rotation with pixdim's spacings: set pixdim to the sform's axis "
             "lengths, or save it with an orthogonal qform (qform_code > 0)";
  return "";
}

}  // namespace skelnav
