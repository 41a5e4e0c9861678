#include "skelnav/io/dicom_payload.hpp"

#include <gdcmAttribute.h>
#include <gdcmReader.h>
#include <gdcmTag.h>
#include <gdcmTransferSyntax.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <system_error>

#include "skelnav/core/error.hpp"

namespace skelnav {

namespace fs = std::filesystem;

namespace {

// An unsigned short image attribute (Rows, Columns, Bits Allocated, ...), 0 when absent.
template <uint16_t Group, uint16_t Element>
uint64_t us_value(const gdcm::DataSet& ds) {
  const gdcm::Tag tag(Group, Element);
  if (!ds.FindDataElement(tag) || ds.GetDataElement(tag).IsEmpty()) return 0;
  gdcm::Attribute<Group, Element> a;
  a.SetFromDataElement(ds.GetDataElement(tag));
  return static_cast<uint64_t>(a.GetValue());
}

// The end of the Pixel Data element (7fe0,0010) of `pixel_bytes` (even-padded) uncompressed
// bytes, from the first such tag and length in the file's first 256 KB, where the header ends
// (little-endian, explicit VR OB/OW or implicit VR); 0 when it is not found there.
uint64_t pixel_data_end(const fs::path& path, uint64_t pixel_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> head(256 << 10);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  const size_t n = static_cast<size_t>(in.gcount());
  const uint64_t length = pixel_bytes + (pixel_bytes & 1);
  auto u32 = [&](size_t at) {
    return static_cast<uint32_t>(head[at]) | static_cast<uint32_t>(head[at + 1]) << 8 |
           static_cast<uint32_t>(head[at + 2]) << 16 | static_cast<uint32_t>(head[at + 3]) << 24;
  };
  for (size_t p = 0; p + 12 <= n; ++p) {
    if (head[p] != 0xE0 || head[p + 1] != 0x7F || head[p + 2] != 0x10 || head[p + 3] != 0x00) continue;
    const bool explicit_vr = (head[p + 4] == 'O' && (head[p + 5] == 'W' || head[p + 5] == 'B')) &&
                             head[p + 6] == 0 && head[p + 7] == 0;
    if (explicit_vr && u32(p + 8) == length) return p + 12 + length;
    if (!explicit_vr && u32(p + 4) == length) return p + 8 + length;
  }
  return 0;
}

}  // namespace

DicomPixelFacts check_dicom_payload(const fs::path& path) {
  DicomPixelFacts facts;
  const gdcm::Tag pixel_group(0x7fe0, 0x0000);  // the image attributes come before it
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.ReadUpToTag(pixel_group))
    throw InputError("cannot read " + path.string() + ": it is not a DICOM file the reader can parse (its header is "
                     "cut or damaged, or it is another kind of file); remove it from the folder or copy it again");
  const gdcm::TransferSyntax syntax = reader.GetFile().GetHeader().GetDataSetTransferSyntax();
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const uint64_t rows = us_value<0x0028, 0x0010>(ds), columns = us_value<0x0028, 0x0011>(ds);
  const uint64_t bits = us_value<0x0028, 0x0100>(ds);
  facts.big_endian_32 = syntax == gdcm::TransferSyntax::ExplicitVRBigEndian && bits == 32;
  if (syntax.IsEncapsulated() || syntax == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) {
    facts.compressed = true;
    return facts;
  }
  uint64_t samples = us_value<0x0028, 0x0002>(ds), frames = 1;
  if (samples == 0) samples = 1;
  if (samples != 1 && samples != 3)  // (GDCM asserts on others)
    throw InputError("cannot read " + path.string() + ": its Samples per Pixel (0028,0002) is " + std::to_string(samples) +
                     ", where an image has 1 (grey) or 3 (colour); the file is damaged: copy or export it again");
  const gdcm::Tag number_of_frames(0x0028, 0x0008);
  if (ds.FindDataElement(number_of_frames)) {
    const gdcm::ByteValue* v = ds.GetDataElement(number_of_frames).GetByteValue();
    if (v != nullptr) {
      const long n = std::strtol(std::string(v->GetPointer(), v->GetLength()).c_str(), nullptr, 10);
      if (n > 1) frames = static_cast<uint64_t>(n);
    }
  }
  if (rows == 0 || columns == 0 || bits == 0)
    throw InputError("cannot read " + path.string() + ": it holds no image (Rows, Columns or Bits Allocated is missing "
                     "or 0); pass a folder of image slices (CT, MR, RT dose)");
  const uint64_t pixel_bytes = (rows * columns * samples * frames * bits + 7) / 8;
  // Where the file must end: after the Pixel Data element found in its header (GDCM
  // gives no offset of it); else at least the pixel data and, when there is one, the 128-byte
  // preamble and "DICM" (a file cut within its other header elements' size would pass then).
  const bool preamble = !reader.GetFile().GetHeader().GetPreamble().IsEmpty();
  const uint64_t lower_bound = (preamble ? 132 : 0) + pixel_bytes;
  const bool little_endian = syntax != gdcm::TransferSyntax::ExplicitVRBigEndian;
  const uint64_t found = little_endian ? pixel_data_end(path, pixel_bytes) : 0;
  const uint64_t expected = found > 0 ? found : lower_bound;
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec && size < expected) {
    const std::string where = found > 0 ? "its pixel data ends at byte " : "its pixel data alone needs at least ";
    throw InputError("cannot read " + path.string() + ": its pixel data is truncated (" + std::to_string(size) +
                     " bytes in the file, where " + where + std::to_string(expected) +
                     "); the file is incomplete: copy or export the series again");
  }
  return facts;
}

}  // namespace skelnav
