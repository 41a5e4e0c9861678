// NIfTI-1 written slab by slab (see nifti_slab_writer.hpp): the header, then the payload
// (slab_payload.hpp), inside the gzip member for .nii.gz.

#include "skelnav/io/nifti_slab_writer.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

template <class T>
void put(std::array<unsigned char, 352>& h, size_t offset, T value) {
  std::memcpy(h.data() + offset, &value, sizeof value);  // (little-endian machines: the header's order)
}

// The unit quaternion (b, c, d; a >= 0 implied) of a proper rotation r (r[row][col]).
std::array<double, 3> quaternion_of(const double r[3][3]) {
  double a = r[0][0] + r[1][1] + r[2][2] + 1, b, c, d;
  if (a > 0.5) {
    a = 0.5 * std::sqrt(a);
    b = 0.25 * (r[2][1] - r[1][2]) / a;
    c = 0.25 * (r[0][2] - r[2][0]) / a;
    d = 0.25 * (r[1][0] - r[0][1]) / a;
  } else {
    // Near a half turn: from the largest diagonal term, for precision.
    const double xd = 1 + r[0][0] - (r[1][1] + r[2][2]), yd = 1 + r[1][1] - (r[0][0] + r[2][2]),
                 zd = 1 + r[2][2] - (r[0][0] + r[1][1]);
    if (xd > 1) {
      b = 0.5 * std::sqrt(xd);
      c = 0.25 * (r[0][1] + r[1][0]) / b;
      d = 0.25 * (r[0][2] + r[2][0]) / b;
      a = 0.25 * (r[2][1] - r[1][2]) / b;
    } else if (yd > 1) {
      c = 0.5 * std::sqrt(yd);
      b = 0.25 * (r[0][1] + r[1][0]) / c;
      d = 0.25 * (r[1][2] + r[2][1]) / c;
      a = 0.25 * (r[0][2] - r[2][0]) / c;
    } else {
      d = 0.5 * std::sqrt(zd);
      b = 0.25 * (r[0][2] + r[2][0]) / d;
      c = 0.25 * (r[1][2] + r[2][1]) / d;
      a = 0.25 * (r[1][0] - r[0][1]) / d;
    }
    if (a < 0) b = -b, c = -c, d = -d;
  }
  return {b, c, d};
}

}  // namespace

bool writes_nifti_slabs(const fs::path& path, const Geometry& g) {
  const std::string ext = lowered_full_extension(path);
  return (ext == ".nii" || ext == ".nii.gz") && g.dims[0] <= 32767 && g.dims[1] <= 32767 && g.dims[2] <= 32767;
}

std::array<unsigned char, 352> nifti_header(const Geometry& g, StoredType type) {
  int16_t datatype = 0, bitpix = 0;
  switch (type) {
    case StoredType::kUint8: datatype = 2, bitpix = 8; break;
    case StoredType::kInt16: datatype = 4, bitpix = 16; break;
    case StoredType::kFloat32: datatype = 16, bitpix = 32; break;
    default: throw std::invalid_argument("nifti_header writes uint8, int16 or float32");
  }
  std::array<unsigned char, 352> h{};
  put<int32_t>(h, 0, 348);  // sizeof_hdr
  h[38] = 'r';              // regular
  const int16_t dim[8] = {3, static_cast<int16_t>(g.dims[0]), static_cast<int16_t>(g.dims[1]),
                          static_cast<int16_t>(g.dims[2]), 1, 1, 1, 1};
  for (size_t a = 0; a < 8; ++a) put<int16_t>(h, 40 + 2 * a, dim[a]);
  put<int16_t>(h, 70, datatype);
  put<int16_t>(h, 72, bitpix);
  // World (RAS) = F * (LPS), F = diag(-1, -1, 1): the rotation's rows 0 and 1 negated.
  double r[3][3];
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) r[row][col] = (row < 2 ? -1.0 : 1.0) * g.direction[static_cast<size_t>(3 * row + col)];
  const double origin[3] = {-g.origin_mm[0], -g.origin_mm[1], g.origin_mm[2]};
  // sform: rotation times spacing, then the origin.
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col)
      put<float>(h, 280 + 16 * static_cast<size_t>(row) + 4 * static_cast<size_t>(col),
                 static_cast<float>(r[row][col] * g.spacing_mm[col]));
    put<float>(h, 280 + 16 * static_cast<size_t>(row) + 12, static_cast<float>(origin[row]));
  }
  // qform: a left-handed grid (det < 0) has qfac -1 and its third axis flipped for the rotation.
  const double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
                     r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
  const double qfac = det < 0 ? -1.0 : 1.0;
  if (qfac < 0)
    for (auto& row : r) row[2] = -row[2];
  const std::array<double, 3> q = quaternion_of(r);
  const float pixdim[8] = {static_cast<float>(qfac), static_cast<float>(g.spacing_mm[0]),
                           static_cast<float>(g.spacing_mm[1]), static_cast<float>(g.spacing_mm[2]), 1, 1, 1, 1};
  for (size_t a = 0; a < 8; ++a) put<float>(h, 76 + 4 * a, pixdim[a]);
  put<float>(h, 108, 352.0f);  // vox_offset
  put<float>(h, 112, 1.0f);    // scl_slope: the values as stored
  h[123] = 2 | 8;              // xyzt_units: mm, s
  std::memcpy(h.data() + 148, "skelnav", 7);  // descrip
  put<int16_t>(h, 252, 1);  // qform_code: scanner
  put<int16_t>(h, 254, 1);  // sform_code: scanner
  for (size_t a = 0; a < 3; ++a) put<float>(h, 256 + 4 * a, static_cast<float>(q[a]));
  for (size_t a = 0; a < 3; ++a) put<float>(h, 268 + 4 * a, static_cast<float>(origin[a]));
  std::memcpy(h.data() + 344, "n+1", 4);  // magic (with its NUL); bytes 348-351: no extension
  return h;
}

void write_nifti_slabs(const fs::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                       const WriteOptions&) {
  if (g.voxel_count() <= 0) throw InputError("cannot write " + path.string() + ": the volume is empty");
  for (int a = 0; a < 3; ++a)
    if (g.dims[static_cast<size_t>(a)] > 32767)
      throw InputError("cannot write " + path.string() + ": NIfTI-1 holds at most 32767 voxels along an axis, this "
                       "scan has " + std::to_string(g.dims[static_cast<size_t>(a)]) + "; write a .nrrd instead");
  // (region_field_io leaves such a grid to write_volume, ITK's writer.)
  const std::array<unsigned char, 352> header = nifti_header(g, type);
  const bool gzip = lowered_full_extension(path) == ".nii.gz";
  write_file_atomically(path, [&](const fs::path& temporary) {
    SlabOutput out(temporary);
    write_slab_payload(out, g, type, fill, gzip ? SlabEncoding::kGzip : SlabEncoding::kRaw, header);
    out.close();
  });
}

}  // namespace skelnav
