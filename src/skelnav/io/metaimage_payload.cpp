// Where a MetaImage's voxels lie (see metaimage_payload.hpp).

#include "skelnav/io/metaimage_payload.hpp"

#include <algorithm>
#include <fstream>
#include <optional>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/itk_types.hpp"

// ITK (private to io/)
#include <itkMetaImageIO.h>

namespace skelnav {

namespace fs = std::filesystem;

// The data of a MetaImage: its header's ElementDataFile (LOCAL: after the header's last line),
// HeaderSize (bytes to skip; -1: the data are the file's end), CompressedData (zlib),
// ElementByteOrderMSB, and the type and sizes ITK read.
PayloadSource metaimage_payload_source(const fs::path& path) {
  auto meta_io = itk::MetaImageIO::New();
  meta_io->SetFileName(path.string());
  meta_io->ReadImageInformation();
  const itk::ImageIOBase& io = *meta_io;
  const MetaImage* meta = meta_io->GetMetaImagePointer();
  PayloadSource s;
  s.what = path.string();
  const std::optional<StoredType> type = detail::stored_type_of(io.GetComponentType());
  if (!type)
    throw InputError("cannot read " + path.string() + ": its ElementType " + detail::component_name(io.GetComponentType()) +
                     " is not one skelnav reads; store the voxels as 8-64 bit integers, float or double");
  s.type = *type;
  s.values = io.GetNumberOfComponents();
  for (unsigned a = 0; a < io.GetNumberOfDimensions(); ++a) s.values *= io.GetDimensions(a);
  s.big_endian = meta->BinaryDataByteOrderMSB();
  s.encoding = meta->CompressedData() ? PayloadEncoding::kGzip : PayloadEncoding::kRaw;
  s.byte_skip = meta->HeaderSize() == -1 ? -1 : std::max(0, meta->HeaderSize());
  s.byte_skip_field = "HeaderSize";
  if (s.byte_skip == -1 && s.encoding != PayloadEncoding::kRaw)
    throw InputError("cannot read " + path.string() + ": its 'HeaderSize = -1' (the data are the file's last bytes) "
                     "is allowed only for uncompressed data; give the header's size in bytes instead");
  const std::string data = meta->ElementDataFileName();
  if (data.empty())
    throw InputError("cannot read " + path.string() + ": its MetaImage header has no ElementDataFile line; add "
                     "'ElementDataFile = LOCAL' (data after the header) or the data file's name as its last line");
  if (data == "LOCAL" || data == "Local" || data == "local") {
    s.file = path;
    std::ifstream in(path, std::ios::binary);
    std::string line;
    uint64_t at = 0;
    bool found = false;
    while (at < (1u << 20) && std::getline(in, line)) {
      at += line.size() + 1;
      if (line.rfind("ElementDataFile", 0) == 0) {
        found = true;
        break;
      }
    }
    if (!found)
      throw InputError("cannot read " + path.string() + ": its ElementDataFile line is not found in its first MB; "
                       "the header is damaged");
    s.offset = at;
  } else {
    if (data.rfind("LIST", 0) == 0 || data.find('%') != std::string::npos)
      throw InputError("cannot read " + path.string() + ": its 'ElementDataFile = " + data.substr(0, 80) +
                       "' splits the voxels over several files, which skelnav does not read; join them into one");
    const fs::path named(data);
    s.file = named.is_absolute() || !path.has_parent_path() ? named : path.parent_path() / named;
    s.what = path.string() + " (data file " + s.file.filename().string() + ")";
  }
  return s;
}

}  // namespace skelnav
