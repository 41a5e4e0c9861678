// NRRD written slab by slab (see nrrd_slab_writer.hpp): the header, then the payload
// (slab_payload.hpp); a .nhdr's payload in its data file.

#include "skelnav/io/nrrd_slab_writer.hpp"

#include <stdexcept>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/slab_payload.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- the header

// The attached header (ending in a blank line), or with `data_file` the detached one (ending
// in the data file's line, as ITK writes it).
std::string header(const Geometry& g, StoredType type, bool gzip, const std::string& data_file = {}) {
  std::string h = "NRRD0004\n# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n";
  h += type == StoredType::kFloat32 ? "type: float\n" : type == StoredType::kInt16 ? "type: short\n" : "type: unsigned char\n";
  h += "dimension: 3\nspace: left-posterior-superior\n";
  h += "sizes: " + std::to_string(g.dims[0]) + " " + std::to_string(g.dims[1]) + " " + std::to_string(g.dims[2]) + "\n";
  h += "space directions:";
  for (int c = 0; c < 3; ++c) {  // column c of the direction, times spacing c
    h += " (";
    for (int r = 0; r < 3; ++r) {
      if (r) h += ",";  // (+= : GCC 12 warns falsely on "," + string, its bug 105329)
      h += header_number(g.direction[static_cast<size_t>(3 * r + c)] * g.spacing_mm[c]);
    }
    h += ")";
  }
  h += "\nkinds: domain domain domain\n";
  if (type != StoredType::kUint8) h += "endian: little\n";
  h += gzip ? "encoding: gzip\n" : "encoding: raw\n";
  h += "space origin: (" + header_number(g.origin_mm[0]) + "," + header_number(g.origin_mm[1]) + "," +
       header_number(g.origin_mm[2]) + ")\n";
  h += data_file.empty() ? std::string("\n") : "data file: " + data_file + "\n";
  return h;
}

}  // namespace

bool writes_nrrd_slabs(const fs::path& path) {
  const std::string ext = lowered_full_extension(path);
  return ext == ".nrrd" || ext == ".nhdr";
}

void write_nrrd_slabs(const fs::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                      const WriteOptions& options) {
  if (type != StoredType::kFloat32 && type != StoredType::kInt16 && type != StoredType::kUint8)
    throw std::invalid_argument("write_nrrd_slabs writes float32, int16 or uint8");
  if (g.voxel_count() <= 0) throw InputError("cannot write " + path.string() + ": the volume is empty");
  const SlabEncoding encoding = options.compress ? SlabEncoding::kGzip : SlabEncoding::kRaw;
  if (lowered_full_extension(path) != ".nhdr") {
    write_file_atomically(path, [&](const fs::path& temporary) {
      SlabOutput out(temporary);
      const std::string h = header(g, type, options.compress);
      out.write(h.data(), h.size());
      write_slab_payload(out, g, type, fill, encoding);
      out.close();
    });
    return;
  }
  // Detached: the data file beside the header, named as ITK names it.
  write_detached_atomically(path, [&](const fs::path& staged_header) {
    const std::string data_file = path.stem().string() + (options.compress ? ".raw.gz" : ".raw");
    SlabOutput data(staged_header.parent_path() / data_file);
    write_slab_payload(data, g, type, fill, encoding);
    data.close();
    SlabOutput out(staged_header);
    const std::string h = header(g, type, options.compress, data_file);
    out.write(h.data(), h.size());
    out.close();
  });
}

}  // namespace skelnav
