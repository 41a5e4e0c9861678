#include "skelnav/io/nifti_geometry_check.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"

namespace skelnav {
namespace {

constexpr double kMaxSpacingMm = 1e5;
constexpr double kMaxPositionMm = 1e7;

// The first bytes of the file, through zlib (which reads plain files as they are).
std::vector<unsigned char> header_bytes(const std::filesystem::path& path, size_t count) {
  std::vector<unsigned char> bytes(count);
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) return {};
  const int n = gzread(f, bytes.data(), static_cast<unsigned>(count));
  gzclose(f);
  bytes.resize(n > 0 ? static_cast<size_t>(n) : 0);
  return bytes;
}

// Reads numbers at byte offsets in the header's byte order.
struct Fields {
  const std::vector<unsigned char>& bytes;
  bool swap;
  template <class T>
  T at(size_t offset) const {
    std::array<unsigned char, sizeof(T)> raw{};
    std::memcpy(raw.data(), bytes.data() + offset, sizeof(T));
    if (swap) std::reverse(raw.begin(), raw.end());
    T value;
    std::memcpy(&value, raw.data(), sizeof(T));
    return value;
  }
};

// Where NIfTI-1 and NIfTI-2 keep the fields checked (byte offsets; NIfTI-2 widens them).
struct Layout {
  size_t size, dim, pixdim, qform_code, sform_code, quatern, srow;
  bool wide;  // NIfTI-2: 64-bit dims and double fields, 32-bit codes
};
constexpr Layout kNifti1{348, 40, 76, 252, 254, 256, 280, false};
constexpr Layout kNifti2{540, 16, 104, 344, 348, 352, 400, true};

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& what) {
  throw InputError("cannot read " + path.string() + ": its NIfTI header's " + what +
                   "; the file is damaged or was written wrongly: export the scan again");
}

}  // namespace

void require_possible_nifti_geometry(const std::filesystem::path& path) {
  const std::vector<unsigned char> bytes = header_bytes(path, kNifti2.size);
  if (bytes.size() < 4) return;
  int32_t size = 0;
  std::memcpy(&size, bytes.data(), 4);
  const int32_t swapped = static_cast<int32_t>(__builtin_bswap32(static_cast<uint32_t>(size)));
  const Layout* layout = nullptr;
  bool swap = false;
  for (const Layout* l : {&kNifti1, &kNifti2}) {
    if (size == static_cast<int32_t>(l->size)) layout = l;
    if (swapped == static_cast<int32_t>(l->size)) layout = l, swap = true;
  }
  if (!layout || bytes.size() < layout->size) return;  // not ours to judge: the reader refuses it
  const Fields f{bytes, swap};
  const auto real = [&](size_t offset, int i) {
    return layout->wide ? f.at<double>(offset + 8 * i) : static_cast<double>(f.at<float>(offset + 4 * i));
  };
  const auto dim = [&](int i) {
    return layout->wide ? f.at<int64_t>(layout->dim + 8 * i)
                        : static_cast<int64_t>(f.at<int16_t>(layout->dim + 2 * i));
  };
  const auto code = [&](size_t offset) {
    return layout->wide ? static_cast<int64_t>(f.at<int32_t>(offset)) : static_cast<int64_t>(f.at<int16_t>(offset));
  };
  const int64_t rank = dim(0);
  for (int a = 1; a <= 3; ++a) {
    if (a > rank) break;
    const double s = real(layout->pixdim, a);
    if (!(std::isfinite(s) && std::abs(s) > 0 && std::abs(s) <= kMaxSpacingMm))
      refuse(path, "pixdim[" + std::to_string(a) + "] (voxel size) is " + number_text(s) + " mm");
  }
  if (code(layout->qform_code) > 0) {
    double norm2 = 0;
    for (int i = 0; i < 3; ++i) {
      const double q = real(layout->quatern, i);
      if (!std::isfinite(q)) refuse(path, "quatern_" + std::string(1, "bcd"[i]) + " is not a finite number");
      norm2 += q * q;
    }
    if (norm2 > 1 + 1e-4) refuse(path, "quaternion (quatern_b, c, d) is longer than 1");
    for (int i = 3; i < 6; ++i) {
      const double x = real(layout->quatern, i);
      if (!(std::isfinite(x) && std::abs(x) <= kMaxPositionMm))
        refuse(path, "qoffset_" + std::string(1, "xyz"[i - 3]) + " is " + number_text(x) + " mm");
    }
  }
  if (code(layout->sform_code) > 0) {
    double m[3][4];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        m[r][c] = real(layout->srow, 4 * r + c);
        if (!(std::isfinite(m[r][c]) && std::abs(m[r][c]) <= kMaxPositionMm))
          refuse(path, "srow_" + std::string(1, "xyz"[r]) + "[" + std::to_string(c) + "] is " +
                           number_text(m[r][c]));
      }
    double lengths = 1;
    for (int c = 0; c < 3; ++c) {
      const double len = std::sqrt(m[0][c] * m[0][c] + m[1][c] * m[1][c] + m[2][c] * m[2][c]);
      if (!(len > 0 && len <= kMaxSpacingMm))
        refuse(path, "sform column " + std::to_string(c) + " has length " + number_text(len) + " mm");
      lengths *= len;
    }
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (!(std::abs(det) >= 1e-6 * lengths)) refuse(path, "sform (srow_x, y, z) is singular");
  }
}

}  // namespace skelnav
