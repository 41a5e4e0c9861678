#include "skelnav/io/nifti_payload.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <bit>
#include <optional>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/voxel_stream.hpp"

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


// ---------------------------------------------------------------- layout and NIfTI-2

namespace {

std::optional<StoredType> nifti_stored_type(int datatype) {
  switch (datatype) {
    case 2: return StoredType::kUint8;
    case 4: return StoredType::kInt16;
    case 8: return StoredType::kInt32;
    case 16: return StoredType::kFloat32;
    case 64: return StoredType::kFloat64;
    case 256: return StoredType::kInt8;
    case 512: return StoredType::kUint16;
    case 768: return StoredType::kUint32;
    case 1024: return StoredType::kInt64;
    case 1280: return StoredType::kUint64;
    default: return std::nullopt;
  }
}

const char* nifti_type_text(int datatype) {
  switch (datatype) {
    case 1: return " (1 bit per voxel)";
    case 32: case 1792: case 2048: return " (complex numbers)";
    case 128: case 2304: return " (RGB colour)";
    case 1536: return " (128-bit floats)";
    default: return "";
  }
}

}  // namespace

NiftiLayout nifti_layout(const fs::path& path) {
  NiftiLayout l;
  const HeaderBytes h = read_header_bytes(path);
  if (h.version == 0)
    throw InputError("cannot read " + path.string() + ": it is not a single-file NIfTI-1 or NIfTI-2 file (its header "
                     "does not start with sizeof_hdr 348 or 540 and the magic \"n+1\" or \"n+2\"); check that it is "
                     "complete, or convert a .hdr/.img pair to .nii");
  const unsigned char* header = h.bytes.data();
  const bool swap = h.swap;
  l.version = h.version;
  int64_t dims[8] = {};
  double offset = 0;
  if (l.version == 1) {
    for (size_t i = 0; i < 8; ++i) dims[i] = field<int16_t>(header, 40 + 2 * i, swap);
    l.datatype = field<int16_t>(header, 70, swap);
    offset = field<float>(header, 108, swap);
    l.slope = field<float>(header, 112, swap);
    l.intercept = field<float>(header, 116, swap);
  } else {
    l.datatype = field<int16_t>(header, 12, swap);
    for (size_t i = 0; i < 8; ++i) dims[i] = field<int64_t>(header, 16 + 8 * i, swap);
    offset = static_cast<double>(field<int64_t>(header, 168, swap));
    l.slope = field<double>(header, 176, swap);
    l.intercept = field<double>(header, 184, swap);
  }
  const std::string what = "cannot read " + path.string() + ": its NIfTI-" + std::to_string(l.version) + " header's ";
  if (dims[0] < 1 || dims[0] > 7)
    throw InputError(what + "dim[0] is " + std::to_string(dims[0]) +
                     ", where a NIfTI file has 1 to 7 dimensions; the header is damaged: export the scan again");
  uint64_t values = 1;
  for (int i = 1; i <= dims[0]; ++i) {
    if (dims[i] < 1)
      throw InputError(what + "dim[" + std::to_string(i) + "] is " + std::to_string(dims[i]) +
                       ", where every size is 1 or more; the header is damaged: export the scan again");
    if (values > (uint64_t{1} << 60) / static_cast<uint64_t>(dims[i]))
      throw InputError(what + "dims promise more than 2^60 voxels, beyond any scan; the header is damaged");
    values *= static_cast<uint64_t>(dims[i]);
    l.dims.push_back(dims[i]);
  }
  const std::optional<StoredType> type = nifti_stored_type(l.datatype);
  if (!type)
    throw InputError(what + "datatype is " + std::to_string(l.datatype) + nifti_type_text(l.datatype) +
                     ", which skelnav does not read; save the scan as a scalar integer (8 to 64 bits) or float image");
  const int minimum = l.version == 1 ? 352 : 544;
  if (!(offset >= 348) || !std::isfinite(offset) || offset > 1e12 || offset != std::floor(offset))
    throw InputError(what + "vox_offset is " + number_text(offset) + ", where the voxels of a single-file NIfTI start " +
                     "at byte " + std::to_string(minimum) + " or later; the header is damaged: export the scan again");
  // NIfTI: scl_slope 0 (or not a number) means the values are stored unscaled.
  if (!(l.slope != 0) || !std::isfinite(l.slope) || !std::isfinite(l.intercept)) {
    l.slope = 1;
    l.intercept = 0;
  }
  unsigned char magic[2] = {0, 0};
  std::ifstream(path, std::ios::binary).read(reinterpret_cast<char*>(magic), 2);
  const bool gzip = magic[0] == 0x1f && magic[1] == 0x8b;
  l.source.file = path;
  l.source.offset = 0;
  l.source.encoding = gzip ? PayloadEncoding::kGzip : PayloadEncoding::kRaw;
  l.source.byte_skip = static_cast<int64_t>(offset);
  l.source.byte_skip_field = "vox_offset";
  l.source.type = *type;
  const bool little_host = std::endian::native == std::endian::little;
  l.source.big_endian = little_host == swap;
  l.source.values = values;
  l.source.what = path.string();
  l.source.fix = "the file is truncated, or its header (dims, datatype or vox_offset) does not describe its data: "
                 "copy or export it again";
  return l;
}

std::vector<unsigned char> nifti1_header_for_itk(const fs::path& path) {
  const HeaderBytes h = read_header_bytes(path);
  if (h.version == 0) return {};
  const unsigned char* in = h.bytes.data();
  const bool swap = h.swap;
  const bool v2 = h.version == 2;
  // The fields, as doubles, from either version.
  int64_t dims[8];
  double pixdim[8], quatern[6], srow[12];
  for (size_t i = 0; i < 8; ++i) {
    dims[i] = v2 ? field<int64_t>(in, 16 + 8 * i, swap) : field<int16_t>(in, 40 + 2 * i, swap);
    pixdim[i] = v2 ? field<double>(in, 104 + 8 * i, swap) : field<float>(in, 76 + 4 * i, swap);
  }
  for (size_t i = 0; i < 6; ++i) quatern[i] = v2 ? field<double>(in, 352 + 8 * i, swap) : field<float>(in, 256 + 4 * i, swap);
  for (size_t i = 0; i < 12; ++i) srow[i] = v2 ? field<double>(in, 400 + 8 * i, swap) : field<float>(in, 280 + 4 * i, swap);
  const int datatype = v2 ? field<int16_t>(in, 12, swap) : field<int16_t>(in, 70, swap);
  const int bitpix = v2 ? field<int16_t>(in, 14, swap) : field<int16_t>(in, 72, swap);
  const double slope = v2 ? field<double>(in, 176, swap) : field<float>(in, 112, swap);
  const double inter = v2 ? field<double>(in, 184, swap) : field<float>(in, 116, swap);
  const int units = v2 ? field<int32_t>(in, 500, swap) : in[123];
  int qform_code = v2 ? field<int32_t>(in, 344, swap) : field<int16_t>(in, 252, swap);
  const int sform_code = v2 ? field<int32_t>(in, 348, swap) : field<int16_t>(in, 254, swap);
  // The sform first, as nibabel and FSL read it, when ITK can take it: perpendicular axes
  // (their lengths become pixdim, the spacings). ITK 5.2 itself prefers the qform unless the
  // sform_code is 1, and refuses an sform whose lengths are not pixdim's.
  bool sform_first = false;
  if (sform_code > 0) {
    double length[3];
    for (size_t c = 0; c < 3; ++c)
      length[c] = std::sqrt(srow[c] * srow[c] + srow[4 + c] * srow[4 + c] + srow[8 + c] * srow[8 + c]);
    bool perpendicular = length[0] > 0 && length[1] > 0 && length[2] > 0 && std::isfinite(length[0] + length[1] + length[2]);
    for (size_t i = 0; i < 3 && perpendicular; ++i)
      for (size_t j = i + 1; j < 3; ++j) {
        const double cos = (srow[i] * srow[j] + srow[4 + i] * srow[4 + j] + srow[8 + i] * srow[8 + j]) / (length[i] * length[j]);
        if (std::abs(cos) > 1e-5) perpendicular = false;
      }
    if (perpendicular) {
      sform_first = true;
      qform_code = 0;
      for (size_t a = 0; a < 3; ++a) pixdim[a + 1] = length[a];
    }
  }
  if (!v2 && !sform_first) return {};  // ITK reads the file's own header
  std::vector<unsigned char> out(352, 0);
  auto put = [&](size_t at, auto value) { std::memcpy(out.data() + at, &value, sizeof value); };
  put(0, int32_t{348});
  put(40, static_cast<int16_t>(std::clamp<int64_t>(dims[0], 1, 3)));
  // The sizes do not shape the geometry; ITK needs them in range only.
  for (size_t i = 1; i <= 7; ++i) put(40 + 2 * i, static_cast<int16_t>(i <= 3 ? std::clamp<int64_t>(dims[i], 1, 32767) : 1));
  put(70, static_cast<int16_t>(datatype));
  put(72, static_cast<int16_t>(bitpix));
  for (size_t i = 0; i < 8; ++i) put(76 + 4 * i, static_cast<float>(pixdim[i]));
  put(108, 352.0f);
  put(112, static_cast<float>(slope));
  put(116, static_cast<float>(inter));
  out[123] = static_cast<unsigned char>(units & 0xff);
  put(252, static_cast<int16_t>(qform_code));
  put(254, static_cast<int16_t>(sform_code));
  for (size_t i = 0; i < 6; ++i) put(256 + 4 * i, static_cast<float>(quatern[i]));
  for (size_t i = 0; i < 12; ++i) put(280 + 4 * i, static_cast<float>(srow[i]));
  std::memcpy(out.data() + 344, "n+1\0", 4);
  return out;
}

}  // namespace skelnav
