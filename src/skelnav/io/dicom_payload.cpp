#include "skelnav/io/dicom_payload.hpp"

#include <gdcmAttribute.h>
#include <gdcmReader.h>
#include <gdcmTag.h>
#include <gdcmTransferSyntax.h>

#include <cstdint>
#include <cstdlib>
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

}  // namespace

void check_dicom_payload(const fs::path& path) {
  const gdcm::Tag pixel_group(0x7fe0, 0x0000);  // the image attributes come before it
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  if (!reader.ReadUpToTag(pixel_group)) return;  // ITK says what is wrong
  const gdcm::TransferSyntax syntax = reader.GetFile().GetHeader().GetDataSetTransferSyntax();
  if (syntax.IsEncapsulated() || syntax == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) return;
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const uint64_t rows = us_value<0x0028, 0x0010>(ds), columns = us_value<0x0028, 0x0011>(ds);
  const uint64_t bits = us_value<0x0028, 0x0100>(ds);
  uint64_t samples = us_value<0x0028, 0x0002>(ds), frames = 1;
  if (samples == 0) samples = 1;
  const gdcm::Tag number_of_frames(0x0028, 0x0008);
  if (ds.FindDataElement(number_of_frames)) {
    const gdcm::ByteValue* v = ds.GetDataElement(number_of_frames).GetByteValue();
    if (v != nullptr) {
      const long n = std::strtol(std::string(v->GetPointer(), v->GetLength()).c_str(), nullptr, 10);
      if (n > 1) frames = static_cast<uint64_t>(n);
    }
  }
  if (rows == 0 || columns == 0 || bits == 0) return;  // not an image: ITK says so
  const uint64_t pixel_bytes = (rows * columns * samples * frames * bits + 7) / 8;
  // A lower bound on the file's size: the pixel data and, when there is one, the 128-byte
  // preamble and "DICM" (GDCM gives no position of the pixel data to do better; the other
  // header elements are not counted, so a file cut within its last few kilobytes passes).
  const bool preamble = !reader.GetFile().GetHeader().GetPreamble().IsEmpty();
  const uint64_t expected = (preamble ? 132 : 0) + pixel_bytes;
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (!ec && size < expected) {
    throw InputError("cannot read " + path.string() + ": its pixel data is truncated (" + std::to_string(size) +
                     " bytes in the file, where its pixel data alone needs at least " + std::to_string(expected) +
                     "); the file is incomplete: copy or export the series again");
  }
}

}  // namespace skelnav
