#include "skelnav/io/dicom_length_check.hpp"

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

constexpr int kMaxDepth = 32;
constexpr uint32_t kUndefined = 0xFFFFFFFFu;

// The value representations of DICOM (PS3.5 6.2), as GDCM knows them.
bool is_known_vr(unsigned char a, unsigned char b) {
  static constexpr const char* kVrs[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO",
                                         "LT", "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ",
                                         "SS", "ST", "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  for (const char* vr : kVrs)
    if (vr[0] == a && vr[1] == b) return true;
  return false;
}

struct Walker {
  std::ifstream in;
  const std::filesystem::path& path;
  uint64_t file_size = 0;
  bool explicit_vr = true, big_endian = false;
  // A dataset without the Part 10 header: the VR encoding guessed element by element, as GDCM
  // reads such files (explicit when the two bytes after the tag are a VR it knows).
  bool guess_vr = false;
  bool native = false;  // an uncompressed transfer syntax: pixel data of a defined length
  std::string syntax;

  [[noreturn]] void refuse(const std::string& what) const {
    throw InputError("cannot read DICOM file " + path.string() + ": " + what +
                     " (a damaged or incomplete copy); copy it again, or remove it from the folder");
  }
  uint64_t pos() { return static_cast<uint64_t>(in.tellg()); }
  bool read(unsigned char* b, size_t n) { return static_cast<bool>(in.read(reinterpret_cast<char*>(b), static_cast<std::streamsize>(n))); }
  uint32_t number(const unsigned char* b, size_t n, bool be) const {
    uint32_t v = 0;
    for (size_t i = 0; i < n; ++i) v |= uint32_t{b[be ? n - 1 - i : i]} << (8 * i);
    return v;
  }
  static std::string tag_text(uint32_t group, uint32_t element) {
    char text[16];
    std::snprintf(text, sizeof text, "(%04X,%04X)", group, element);
    return text;
  }
  void skip(uint64_t length, uint32_t group, uint32_t element) {
    if (length > file_size - pos())
      refuse(std::string(group == 0x7FE0 && element == 0x0010 ? "its pixel data is truncated" : "it is truncated") +
             ": element " + tag_text(group, element) + " claims " + std::to_string(length) + " bytes where " +
             std::to_string(file_size - pos()) + " are left");
    in.seekg(static_cast<std::streamoff>(length), std::ios::cur);
  }

  // A read of an element's header ran out of file: GDCM stops there in a Part 10 file's data
  // set, but asserts in its file meta group and in a bare data set (fuzz-dicom): refused.
  bool cut_header(bool meta_only) {
    if (guess_vr || meta_only)
      refuse("it ends inside the header of an element, at byte " + std::to_string(file_size));
    return false;
  }

  // Elements until `end` (a defined length), or until the delimiter (fffe,e00d / e0dd) that
  // ends an undefined length; returns false at the end of the file.
  // `fragments`: the items of encapsulated pixel data, whose values are compressed bytes.
  bool elements(uint64_t end, int depth, bool meta_only = false, std::string* transfer_syntax = nullptr,
                bool fragments = false) {
    if (depth > kMaxDepth) refuse("nests sequences deeper than " + std::to_string(kMaxDepth) + " levels");
    while (pos() < end) {
      const uint64_t start = pos();
      unsigned char h[8];
      if (!read(h, 4)) return cut_header(meta_only);
      const bool be = big_endian && !meta_only;
      const uint32_t group = number(h, 2, be), element = number(h + 2, 2, be);
      if (meta_only && group != 0x0002) {
        in.seekg(static_cast<std::streamoff>(start));
        return true;
      }
      if (group == 0xFFFE) {  // item or delimiter: a 4-byte length, no VR
        if (!read(h + 4, 4)) return cut_header(meta_only);
        const uint32_t length = number(h + 4, 4, be);
        if (element == 0xE00D || element == 0xE0DD) return true;  // the end of what contains it
        if (element != 0xE000) return true;                      // not ours to judge
        if (fragments) {
          if (length == kUndefined) refuse("has a pixel data fragment of undefined length");
          skip(length, group, element);
          continue;
        }
        if (length == kUndefined) {
          if (!elements(UINT64_MAX, depth + 1)) return false;
        } else {
          if (length > file_size - pos()) skip(length, group, element);
          if (!elements(pos() + length, depth + 1)) return false;
        }
        continue;
      }
      uint32_t length = 0;
      bool sequence = false;
      bool explicit_here = explicit_vr || meta_only;
      if (guess_vr) {
        if (!read(h + 4, 2)) return cut_header(meta_only);
        explicit_here = is_known_vr(h[4], h[5]);
        in.seekg(-2, std::ios::cur);
      }
      if (explicit_here) {
        if (!read(h + 4, 2)) return cut_header(meta_only);
        const std::string vr{static_cast<char>(h[4]), static_cast<char>(h[5])};
        if (!std::isupper(h[4]) || !std::isupper(h[5])) {
          // GDCM asserts on a file meta group not in explicit VR, as DICOM requires it to be.
          if (meta_only) refuse("its file meta information (group 0002) is not in explicit VR little endian");
          return false;  // not a VR: leave the file to GDCM
        }
        if (meta_only && !is_known_vr(h[4], h[5]))  // (GDCM asserts on it: fuzz-dicom, "UM")
          refuse("its file meta information (group 0002) has an element " + tag_text(group, element) +
                 " whose value representation is not one DICOM defines");
        const bool long_form = vr == "OB" || vr == "OD" || vr == "OF" || vr == "OL" || vr == "OW" || vr == "OV" ||
                               vr == "SQ" || vr == "SV" || vr == "UC" || vr == "UN" || vr == "UR" || vr == "UT" ||
                               vr == "UV";
        sequence = vr == "SQ";
        if (long_form) {
          unsigned char l[6];
          if (!read(l, 6)) return cut_header(meta_only);
          length = number(l + 2, 4, be);
        } else {
          unsigned char l[2];
          if (!read(l, 2)) return cut_header(meta_only);
          length = number(l, 2, be);
        }
      } else {
        unsigned char l[4];
        if (!read(l, 4)) return cut_header(meta_only);
        length = number(l, 4, be);
      }
      if (length == kUndefined) {  // a sequence, or encapsulated pixel data: items to a delimiter
        const bool pixel_data = group == 0x7FE0 && element == 0x0010;
        // GDCM asserts on undefined-length pixel data in a syntax that does not encapsulate.
        if (pixel_data && native) refuse("its pixel data has an undefined length in the uncompressed transfer syntax " + syntax);
        if (!elements(UINT64_MAX, depth + 1, false, nullptr, pixel_data)) return false;
        continue;
      }
      if (transfer_syntax && group == 0x0002 && element == 0x0010 && length < 256) {
        std::string uid(length, '\0');
        if (length > file_size - pos()) skip(length, group, element);
        in.read(uid.data(), length);
        while (!uid.empty() && (uid.back() == '\0' || uid.back() == ' ')) uid.pop_back();
        *transfer_syntax = uid;
        continue;
      }
      if (sequence) {
        if (length > file_size - pos()) skip(length, group, element);
        if (!elements(pos() + length, depth + 1)) return false;
        continue;
      }
      skip(length, group, element);
    }
    return true;
  }
};

}  // namespace

namespace {

// Walks the file (see the header); InputError from a Part 10 file or a bare data set alike.
void walk(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return;
  Walker w{std::ifstream(path, std::ios::binary), path, static_cast<uint64_t>(size)};
  char magic[4];
  w.in.seekg(128);
  if (size < 132 || !w.in.read(magic, 4) || std::string(magic, 4) != "DICM") {
    // No Part 10 header: GDCM still reads the file as a bare data set and allocates what its
    // lengths claim (fuzz-dicom: 805 MB from 46 bytes), so it is walked as GDCM reads it.
    w.in.clear();
    w.in.seekg(0);
    unsigned char first[2];
    if (!w.read(first, 2)) w.refuse("it is " + std::to_string(size) + " bytes long, too short for DICOM");
    const uint32_t group = w.number(first, 2, false);
    // An image's data set without a Part 10 header starts with group 0008 (identifying
    // elements), in either byte order. GDCM reads anything else too, and it is where the
    // fuzzer kept finding GDCM's failures (groups 0000, 002D, 5500, 5B00): not handed over.
    if (group != 0x0008 && group != 0x0800)
      w.refuse("it has no DICOM Part 10 header (\"DICM\" at byte 128), and does not start as an image's data set "
               "does (group 0008)");
    w.in.seekg(0);
    w.big_endian = group == 0x0800;  // (0008 byte-swapped)
    w.explicit_vr = false;
    w.guess_vr = true;
    w.elements(w.file_size, 0);
    return;
  }
  if (!w.elements(w.file_size, 0, true, &w.syntax)) return;
  // (GDCM asserts on a Part 10 file whose meta group is missing, e.g. a copy cut after "DICM".)
  if (w.syntax.empty()) w.refuse("it has no transfer syntax (0002,0010) in its file meta information");
  if (w.syntax == "1.2.840.10008.1.2.1.99") return;  // deflated: GDCM inflates it first
  w.explicit_vr = w.syntax != "1.2.840.10008.1.2";
  w.big_endian = w.syntax == "1.2.840.10008.1.2.2";
  w.native = w.syntax == "1.2.840.10008.1.2" || w.syntax == "1.2.840.10008.1.2.1" || w.syntax == "1.2.840.10008.1.2.2";
  w.elements(w.file_size, 0);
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
