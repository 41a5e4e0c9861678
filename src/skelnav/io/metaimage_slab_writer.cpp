// MetaImage written slab by slab (see metaimage_slab_writer.hpp): a .mha's header, then the
// payload (slab_payload.hpp), then the payload's size into the header; a .mhd's data file, then
// its header.

#include "skelnav/io/metaimage_slab_writer.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string numbers(double a, double b, double c) {
  return header_number(a) + " " + header_number(b) + " " + header_number(c);
}

// The letters of the nearest LPS axes, as ITK names an orientation: for each index axis the side it
// comes from (R, A or I for a positive step along x, y, z; L, P, S for a negative one), each world
// axis used once, the largest components first.
std::string orientation_letters(const Geometry& g) {
  std::array<char, 3> letters{};
  std::array<bool, 3> world_used{}, column_done{};
  for (int round = 0; round < 3; ++round) {
    int best_col = -1, best_axis = -1;
    double best = -1;
    for (int col = 0; col < 3; ++col) {
      if (column_done[static_cast<size_t>(col)]) continue;
      for (int axis = 0; axis < 3; ++axis) {
        if (world_used[static_cast<size_t>(axis)]) continue;
        const double m = std::abs(g.direction[static_cast<size_t>(3 * axis + col)]);
        if (m > best) best = m, best_col = col, best_axis = axis;
      }
    }
    const bool positive = g.direction[static_cast<size_t>(3 * best_axis + best_col)] > 0;
    static const char kFrom[3][2] = {{'L', 'R'}, {'P', 'A'}, {'S', 'I'}};  // [axis][positive]
    letters[static_cast<size_t>(best_col)] = kFrom[best_axis][positive ? 1 : 0];
    column_done[static_cast<size_t>(best_col)] = world_used[static_cast<size_t>(best_axis)] = true;
  }
  return {letters.begin(), letters.end()};
}

const char* element_type(StoredType type) {
  switch (type) {
    case StoredType::kUint8: return "MET_UCHAR";
    case StoredType::kInt16: return "MET_SHORT";
    case StoredType::kFloat32: return "MET_FLOAT";
    default: throw std::invalid_argument("metaimage_header writes uint8, int16 or float32");
  }
}

constexpr int kSizeDigits = 20;  // CompressedDataSize, zero-padded, so it is written in place

std::string size_digits(uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%0*llu", kSizeDigits, static_cast<unsigned long long>(bytes));
  return buf;
}

}  // namespace

bool writes_metaimage_slabs(const fs::path& path) {
  const std::string ext = lowered_full_extension(path);
  return ext == ".mha" || ext == ".mhd";
}

std::string metaimage_header(const Geometry& g, StoredType type, bool compressed, const std::string& compressed_size,
                             const std::string& data_file) {
  std::string h = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  h += compressed ? "CompressedData = True\nCompressedDataSize = " + compressed_size + "\n" : "CompressedData = False\n";
  h += "TransformMatrix =";
  for (int col = 0; col < 3; ++col)
    for (int row = 0; row < 3; ++row) {
      h += ' ';  // (+= apart: GCC 12 warns falsely on " " + string, its bug 105329)
      h += header_number(g.direction[static_cast<size_t>(3 * row + col)]);
    }
  h += "\nOffset = " + numbers(g.origin_mm[0], g.origin_mm[1], g.origin_mm[2]) + "\n";
  h += "CenterOfRotation = 0 0 0\nAnatomicalOrientation = " + orientation_letters(g) + "\n";
  h += "ElementSpacing = " + numbers(g.spacing_mm[0], g.spacing_mm[1], g.spacing_mm[2]) + "\n";
  h += "DimSize = " + std::to_string(g.dims[0]) + " " + std::to_string(g.dims[1]) + " " + std::to_string(g.dims[2]) + "\n";
  h += std::string("ElementType = ") + element_type(type) + "\nElementDataFile = " + data_file + "\n";
  return h;
}

void write_metaimage_slabs(const fs::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                           const WriteOptions& options) {
  if (g.voxel_count() <= 0) throw InputError("cannot write " + path.string() + ": the volume is empty");
  const SlabEncoding encoding = options.compress ? SlabEncoding::kZlib : SlabEncoding::kRaw;
  if (lowered_full_extension(path) != ".mhd") {
    write_file_atomically(path, [&](const fs::path& temporary) {
      SlabOutput out(temporary);
      const std::string h = metaimage_header(g, type, options.compress, size_digits(0), "LOCAL");
      out.write(h.data(), h.size());
      const uint64_t bytes = write_slab_payload(out, g, type, fill, encoding);
      if (options.compress) {
        const std::string digits = size_digits(bytes);
        out.overwrite(h.find("CompressedDataSize = ") + 21, digits.data(), digits.size());
      }
      out.close();
    });
    return;
  }
  // Detached: the data file beside the header, named as ITK names it; its size is known before
  // the header is written.
  write_detached_atomically(path, [&](const fs::path& staged_header) {
    const std::string data_file = path.stem().string() + (options.compress ? ".zraw" : ".raw");
    SlabOutput data(staged_header.parent_path() / data_file);
    const uint64_t bytes = write_slab_payload(data, g, type, fill, encoding);
    data.close();
    SlabOutput out(staged_header);
    const std::string h = metaimage_header(g, type, options.compress, std::to_string(bytes), data_file);
    out.write(h.data(), h.size());
    out.close();
  });
}

}  // namespace skelnav
