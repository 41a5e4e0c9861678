#include "skelnav/io/dicom_length_check.hpp"

// The walk's driver: the file meta group, a deflated data set, the image attributes GDCM's image
// reader asserts on, and the entry points. The element walker is dicom_element_walker.cpp.

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <zlib.h>

#include <gdcmMediaStorage.h>    // (the SOP class UID told as GDCM tells it)
#include <gdcmTransferSyntax.h>  // (the transfer syntax UID told as GDCM tells it)

#include "skelnav/core/error.hpp"
#include "skelnav/io/dicom_element_walker.hpp"

namespace skelnav {
namespace {

using detail::Encoding;
using detail::GdcmThrows;
using detail::is_known_vr;
using detail::kUndefined;
using detail::long_form;
using detail::Walker;

// ---- The file meta group and the entry points ------------------------------------------------

// The file meta group (group 0002), as GDCM's FileMetaInformation reads it: explicit VR little
// endian, each value allocated before it is read. Returns the transfer syntax; leaves the
// stream at the first element of the data set.
std::string meta_group(Walker& w) {
  std::string syntax;
  bool first = true;
  for (;;) {
    const uint64_t start = w.pos();
    unsigned char h[6];
    if (!w.read(h, 4)) {  // (GDCM asserts where it cannot read the tag after the group: fuzz-dicom)
      if (w.in.gcount() != 0) w.refuse("it ends inside the header of an element, at byte " + std::to_string(w.file_size));
      w.refuse("it ends after its file meta information: it has no data set");
    }
    const uint32_t group = Walker::number(h, 2, false), elem = Walker::number(h + 2, 2, false);
    if (group != 0x0002) {
      w.seek(start);
      break;
    }
    w.need(h + 4, 2);
    if (!std::isupper(h[4]) || !std::isupper(h[5]))
      // GDCM asserts on a file meta group not in explicit VR, as DICOM requires it to be.
      w.refuse("its file meta information (group 0002) is not in explicit VR little endian");
    if (!is_known_vr(h[4], h[5]))  // (GDCM asserts on it: fuzz-dicom, "UM")
      w.refuse("its file meta information (group 0002) has an element " + Walker::tag_text(group, elem) +
               " whose value representation is not one DICOM defines");
    const std::string vr{char(h[4]), char(h[5])};
    // (FileMetaInformation::Read wants it first; else GDCM reads the group as ReadCompat does)
    if (first) w.implicit_with_length = !(elem == 0x0000 && vr == "UL");
    first = false;
    unsigned char l[6];
    uint32_t length;
    if (long_form(vr)) {
      w.need(l, 6);
      length = Walker::number(l + 2, 4, false);
    } else {
      w.need(l, 2);
      length = Walker::number(l, 2, false);
    }
    if (vr == "SQ" || length == kUndefined)  // (GDCM asserts on both in group 0002: fuzz-dicom)
      w.refuse("its file meta information (group 0002) has a sequence or an undefined length, at element " +
               Walker::tag_text(group, elem));
    if (elem == 0x0002 && w.media_storage.empty() && length <= 4096) {  // (GDCM keeps the first)
      std::string value(length, '\0');
      if (length > w.left()) w.skip(length, group, elem);
      w.in.read(value.data(), length);
      std::string uid(value.c_str());
      if (!uid.empty() && uid.back() == ' ') uid.pop_back();
      if (uid.empty()) uid.assign(1, '?');
      w.media_storage = std::move(uid);
      continue;
    }
    if (elem == 0x0010 && syntax.empty()) {  // GDCM keeps the first, to its first NUL
      if (length > w.left()) w.skip(length, group, elem);
      std::string value(std::min<uint32_t>(length, 4096), '\0');
      w.in.read(value.data(), static_cast<std::streamsize>(value.size()));
      w.in.seekg(length - static_cast<std::streamoff>(value.size()), std::ios::cur);
      std::string uid(value.c_str());
      // (present, but no syntax GDCM knows: "?"; assign() spares GCC 12 a false -Wrestrict)
      if (uid.empty() || (length > 4096 && value.find('\0') == std::string::npos)) uid.assign(1, '?');
      syntax = std::move(uid);
      continue;
    }
    w.skip(length, group, elem);
  }
  return syntax;
}

// A deflated data set (explicit VR little endian once inflated): GDCM reads it through an
// inflating stream, holding it whole, and allocates what its lengths claim (fuzz-dicom). So it
// is inflated here (at most kMaxInflated bytes: a bound on what GDCM would hold) and walked in
// memory, its lengths against the inflated size. Inflation that fails ends the stream, as it
// ends GDCM's; GDCM does not read such a data set again another way.
constexpr uint64_t kMaxInflated = uint64_t{256} << 20;

void walk_deflated(Walker& w) {
  std::string inflated;
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) return;
  std::vector<char> input(1 << 16), output(1 << 16);
  int status = Z_OK;
  while (status == Z_OK) {
    if (z.avail_in == 0) {
      w.in.read(input.data(), static_cast<std::streamsize>(input.size()));
      z.avail_in = static_cast<uInt>(w.in.gcount());
      z.next_in = reinterpret_cast<Bytef*>(input.data());
      if (z.avail_in == 0) break;
    }
    z.next_out = reinterpret_cast<Bytef*>(output.data());
    z.avail_out = static_cast<uInt>(output.size());
    status = inflate(&z, Z_NO_FLUSH);
    inflated.append(output.data(), output.size() - z.avail_out);
    if (inflated.size() > kMaxInflated) {
      inflateEnd(&z);
      w.refuse("its deflated data set inflates to more than " + std::to_string(kMaxInflated >> 20) + " MB");
    }
  }
  inflateEnd(&z);
  std::istringstream data(std::move(inflated));
  data.seekg(0, std::ios::end);
  Walker d{data, w.path, static_cast<uint64_t>(data.tellg()), w.native, false, w.syntax};
  d.seek(0);
  try {
    d.data_set(Encoding::kExplicit, false);
  } catch (const GdcmThrows&) {
    // GDCM gives up
  }
}

// Walks the file (see the header); InputError from a Part 10 file or a bare data set alike.
// GDCM's image reader asserts that Bits Stored <= Bits Allocated (fuzz seed 48: a bare data set
// of encapsulated pixel data with neither, whose codec header then gave Bits Stored).
void require_pixel_format(const Walker& w) {
  if (!w.saw_pixel_data) return;
  if (w.bits_allocated < 0)
    w.refuse("it has pixel data but no Bits Allocated (0028,0100)");
  if (w.bits_stored > w.bits_allocated)
    w.refuse("its Bits Stored (0028,0101) is " + std::to_string(w.bits_stored) + ", more than its Bits Allocated (" +
             std::to_string(w.bits_allocated) + ")");
}

void walk(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return;
  std::ifstream file(path, std::ios::binary);
  Walker w{file, path, static_cast<uint64_t>(size), false, false, {}};
  char magic[4];
  w.in.seekg(128);
  if (size < 132 || !w.in.read(magic, 4) || std::string(magic, 4) != "DICM") {
    // No Part 10 header: GDCM still reads the file as a bare data set and allocates what its
    // lengths claim (fuzz-dicom: 805 MB from 46 bytes), so it is walked as GDCM reads it.
    w.seek(0);
    unsigned char first[6];
    if (!w.read(first, 2)) w.refuse("it is " + std::to_string(size) + " bytes long, too short for DICOM");
    const uint32_t group = Walker::number(first, 2, false);
    // An image's data set without a Part 10 header starts with group 0008 (identifying
    // elements), in either byte order. GDCM reads anything else too, and it is where the
    // fuzzer kept finding GDCM's failures (groups 0000, 002D, 5500, 5B00): not handed over.
    if (group != 0x0008 && group != 0x0800)
      w.refuse("it has no DICOM Part 10 header (\"DICM\" at byte 128), and does not start as an image's data set "
               "does (group 0008)");
    w.bare = true;
    w.implicit_with_length = true;
    w.seek(0);
    w.need(first, 6);
    // GDCM's FileMetaInformation::ReadCompat: explicit VR when the first element's VR bytes
    // are a VR (or "??"), big endian when the group reads 0800; implicit VR big endian it refuses.
    const bool be = group == 0x0800;
    const bool explicit_vr = is_known_vr(first[4], first[5]) || (first[4] == '?' && first[5] == '?');
    if (be && !explicit_vr) return;  // GDCM gives up at once ("Virtual Big Endian Implicit")
    w.read_like_gdcm(0, explicit_vr ? Encoding::kExplicit : Encoding::kImplicit, be);
    require_pixel_format(w);
    return;
  }
  w.syntax = meta_group(w);
  // (GDCM asserts on a Part 10 file whose meta group is missing, e.g. a copy cut after "DICM".)
  if (w.syntax.empty()) w.refuse("it has no transfer syntax (0002,0010) in its file meta information");
  const gdcm::TransferSyntax ts(gdcm::TransferSyntax::GetTSType(w.syntax.c_str()));
  if (!ts.IsValid()) return;  // a syntax GDCM does not know: it reads no further ("Meta Header issue")
  if (ts == gdcm::TransferSyntax::DeflatedExplicitVRLittleEndian) return walk_deflated(w);
  const bool explicit_vr = ts.GetNegociatedType() == gdcm::TransferSyntax::Explicit;
  const bool be = ts.GetSwapCode() == gdcm::SwapCode::BigEndian;
  if (be && !explicit_vr) return;  // GDCM gives up at once ("Virtual Big Endian Implicit")
  w.native = !ts.IsEncapsulated();
  w.read_like_gdcm(w.pos(), explicit_vr ? Encoding::kExplicit : Encoding::kImplicit, be);
  require_pixel_format(w);
  // GDCM's image reader (ITK's, and so ours) asserts on a file its meta group declares to be
  // a known object that is no image (a structured report, an RT plan) when the data set has no
  // SOP Class UID of its own (fuzz-dicom: a 494-byte SR).
  const auto ms = gdcm::MediaStorage::GetMSType(w.media_storage.c_str());
  if (ms != gdcm::MediaStorage::MS_END && !gdcm::MediaStorage::IsImage(ms) && !w.saw_sop_class)
    w.refuse("it declares a SOP class that is not an image's (" + w.media_storage +
             ") and has no SOP Class UID (0008,0016); it is not an image skelnav reads");
  // It asserts too on an RT dose with a Grid Frame Offset Vector (3004,000C) but no Number of
  // Frames (0028,0008) (fuzz-dicom, 1958 bytes; also pydicom's rtdose_1frame.dcm, a dose of
  // one frame that leaves it out), or with fewer than 2 offsets (it reads the second).
  const auto sop = gdcm::MediaStorage::GetMSType(w.sop_class.c_str());
  // ITK's reading of a named file's header asserts in GDCM on a Samples per Pixel other than 1,
  // 3 or 4 (fuzz seeds 46 and 47: 39 and 2), before dicom_payload's own check of it.
  if (w.samples_per_pixel >= 0 && w.samples_per_pixel != 1 && w.samples_per_pixel != 3 && w.samples_per_pixel != 4)
    w.refuse("its Samples per Pixel (0028,0002) is " + std::to_string(w.samples_per_pixel) +
             ", where an image has 1 (grey) or 3 (colour)");
  const bool dose = ms == gdcm::MediaStorage::RTDoseStorage || sop == gdcm::MediaStorage::RTDoseStorage;
  if (dose && w.saw_grid_offsets && w.saw_frames && w.grid_offsets < 2)
    w.refuse("it is an RT dose whose Grid Frame Offset Vector (3004,000C) has fewer than 2 values, on which GDCM's "
             "image reader aborts");
  if (dose && w.saw_grid_offsets && !w.saw_frames)
    w.refuse("it is an RT dose with frame offsets (3004,000C) but no Number of Frames (0028,0008), which GDCM's "
             "image reader needs "
             "(a dose of one frame may leave it out: add (0028,0008) = 1)");
}

bool has_part10_header(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4];
  in.seekg(128);
  return in.read(magic, 4) && std::string(magic, 4) == "DICM";
}

}  // namespace

void require_dicom_lengths_within_file(const std::filesystem::path& path) { walk(path); }

bool dicom_folder_file_is_safe(const std::filesystem::path& path) {
  try {
    walk(path);
    return true;
  } catch (const InputError&) {
    if (has_part10_header(path)) throw;
    return false;
  }
}

}  // namespace skelnav
