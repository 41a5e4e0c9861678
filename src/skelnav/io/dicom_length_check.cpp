#include "skelnav/io/dicom_length_check.hpp"

// Sections: the value representations as GDCM tells them; the walker (one element, a sequence,
// an item, a data set); GDCM's second readings after a parse failure; the file meta group and
// the entry points.

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <zlib.h>

#include <gdcmMediaStorage.h>    // (the SOP class UID told as GDCM tells it)
#include <gdcmTransferSyntax.h>  // (the transfer syntax UID told as GDCM tells it)

#include "skelnav/core/error.hpp"
#include "skelnav/io/jpeg_header_check.hpp"

namespace skelnav {
namespace {

constexpr int kMaxDepth = 32;
constexpr uint32_t kUndefined = 0xFFFFFFFFu;

// ---- Value representations, as GDCM tells them from a file's two bytes ---------------------

// GDCM's VR::GetVRTypeFromFile: one DICOM defines (PS3.5 6.2); else, when both bytes are
// printable (0x20..0x7E), "UN" (a VR newer than GDCM, read with a 4-byte length); else invalid.
enum class VrKind { kKnown, kUnknownPrintable, kInvalid };

bool is_known_vr(unsigned char a, unsigned char b) {
  static constexpr const char* kVrs[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO", "LT",
                                         "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
                                         "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  for (const char* vr : kVrs)
    if (vr[0] == a && vr[1] == b) return true;
  return false;
}

VrKind vr_kind(unsigned char a, unsigned char b) {
  if (is_known_vr(a, b)) return VrKind::kKnown;
  if (a >= 0x20 && a <= 0x7E && b >= 0x20 && b <= 0x7E) return VrKind::kUnknownPrintable;
  return VrKind::kInvalid;
}

// A VR whose length is 4 bytes after 2 reserved ones (GDCM's VR::VL32).
bool long_form(const std::string& vr) {
  for (const char* v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
    if (vr == v) return true;
  return false;
}

// The image attributes GDCM's image reader takes through gdcm::Attribute, which asserts that an
// explicit VR is the dictionary's (or UN): their one VR (fuzz-dicom: SamplesPerPixel as "AS").
const char* image_attribute_vr(uint32_t group, uint32_t element) {
  struct Entry {
    uint16_t group, element;
    const char* vr;
  };
  static constexpr Entry kTable[] = {
      {0x0020, 0x0032, "DS"}, {0x0020, 0x0037, "DS"}, {0x0028, 0x0002, "US"}, {0x0028, 0x0004, "CS"},
      {0x0028, 0x0006, "US"}, {0x0028, 0x0008, "IS"}, {0x0028, 0x0009, "AT"}, {0x0028, 0x0010, "US"},
      {0x0028, 0x0011, "US"}, {0x0028, 0x0030, "DS"}, {0x0028, 0x0100, "US"}, {0x0028, 0x0101, "US"},
      {0x0028, 0x0102, "US"}, {0x0028, 0x0103, "US"}, {0x0028, 0x1052, "DS"}, {0x0028, 0x1053, "DS"},
      {0x3004, 0x000C, "DS"}, {0x3004, 0x000E, "DS"}};
  for (const Entry& e : kTable)
    if (e.group == group && e.element == element) return e.vr;
  return nullptr;
}

// How GDCM reads an element's header (its element classes):
// - kExplicit: the VR from the file; an invalid one is a parse failure (ExplicitDataElement);
// - kImplicit: no VR, a 4-byte length (ImplicitDataElement);
// - kGuess: explicit where the VR bytes are not invalid, else implicit (ExplicitImplicitDataElement);
// - kVr16: explicit, an invalid VR read as one with a 2-byte length (VR16ExplicitDataElement).
enum class Encoding { kExplicit, kImplicit, kGuess, kVr16 };

// What GDCM throws, as far as the walk needs it: a ParseException (which makes its Reader read
// the data set again another way, gdcmReader.cxx) or any other exception (it gives up cleanly:
// Read() returns false, after allocating only what the walk checked so far).
struct GdcmThrows {
  bool parse = false;
  bool invalid_vr = false;    // the failing element's VR as GDCM holds it
  bool un_vr = false;
  bool gives_up = false;      // a C string, which only GDCM's last catch (...) takes
  uint32_t group = 0, element = 0;
  uint64_t at = 0;            // where the failing element starts
};

struct Walker {
  std::istream& in;
  const std::filesystem::path& path;
  uint64_t file_size = 0;
  bool native = false;  // an uncompressed transfer syntax: pixel data of a defined length
  bool bare = false;    // a data set without the Part 10 header (GDCM asserts where it is cut)
  std::string syntax;
  bool odd_value = false;  // the last element read had a value of odd length
  // GDCM adds up the lengths of what is being read here (Item::GetLength): in a sequence or an
  // item of a defined length, and in a bare data set in implicit VR, down to its innermost items.
  bool lengths_added = false;
  // GDCM reads an implicit VR data set with the file's length (ReadWithLength, adding lengths up)
  // when it has no Part 10 header, or when its meta group does not start with (0002,0000) UL.
  bool implicit_with_length = false;
  std::string media_storage;   // the meta group's Media Storage SOP Class UID (0002,0002)
  bool saw_sop_class = false;  // a SOP Class UID (0008,0016) in the data set itself
  std::string sop_class;       // its value (the first read)
  bool saw_frames = false;     // a Number of Frames (0028,0008) in the data set itself
  bool saw_grid_offsets = false;  // an RT dose's Grid Frame Offset Vector (3004,000C)
  int64_t grid_offsets = 0;       // its number of values (the first read)
  int64_t samples_per_pixel = -1; // (0028,0002), the first read; -1 when absent
  int64_t bits_allocated = -1;    // (0028,0100), the same
  int64_t bits_stored = -1;       // (0028,0101), the same
  bool saw_pixel_data = false;    // (7FE0,0010) of a length other than 0, in the data set itself

  [[noreturn]] void refuse(const std::string& what) const {
    throw InputError("cannot read DICOM file " + path.string() + ": " + what +
                     " (a damaged or incomplete copy); copy it again, or remove it from the folder");
  }
  uint64_t pos() { return static_cast<uint64_t>(in.tellg()); }
  uint64_t left() { return file_size - pos(); }
  bool read(unsigned char* b, size_t n) {
    return static_cast<bool>(in.read(reinterpret_cast<char*>(b), static_cast<std::streamsize>(n)));
  }
  void need(unsigned char* b, size_t n) {
    if (!read(b, n)) refuse("it ends inside the header of an element, at byte " + std::to_string(file_size));
  }
  void seek(uint64_t to) {
    in.clear();
    in.seekg(static_cast<std::streamoff>(to));
  }
  static uint32_t number(const unsigned char* b, size_t n, bool be) {
    uint32_t v = 0;
    for (size_t i = 0; i < n; ++i) v |= uint32_t{b[be ? n - 1 - i : i]} << (8 * i);
    return v;
  }
  static std::string tag_text(uint32_t group, uint32_t element) {
    char text[16];
    std::snprintf(text, sizeof text, "(%04X,%04X)", group, element);
    return text;
  }
  // A value GDCM allocates (ByteValue::SetLength) before it reads it: first against the file.
  void skip(uint64_t length, uint32_t group, uint32_t element) {
    if (length > left())
      refuse(std::string(group == 0x7FE0 && element == 0x0010 ? "its pixel data is truncated" : "it is truncated") +
             ": element " + tag_text(group, element) + " claims " + std::to_string(length) + " bytes where " +
             std::to_string(left()) + " are left");
    in.seekg(static_cast<std::streamoff>(length), std::ios::cur);
  }

  // ---- One element -------------------------------------------------------------------------

  // The end of what an element read tells its data set.
  enum class Read { kElement, kItemEnd, kEndOfFile };

  // One element at the current position, read as GDCM reads it with `enc`. Sequences and
  // encapsulated pixel data are walked to their ends. `vr_before`: the VR GDCM's reused element
  // still holds from the one before (a parse failure reports it); updated.
  Read element(Encoding enc, bool be, int depth, std::string& vr_before) {
    const uint64_t start = pos();
    odd_value = false;
    unsigned char h[4];
    if (!read(h, 4)) {
      // GDCM's data set loop ends where a tag cannot be read; it asserts on a bare data set cut there.
      if (bare && in.gcount() != 0) refuse("it ends inside the header of an element, at byte " + std::to_string(file_size));
      return Read::kEndOfFile;
    }
    const uint32_t group = number(h, 2, be), elem = number(h + 2, 2, be);
    if (depth == 0 && group == 0x0008 && elem == 0x0016) saw_sop_class = true;
    if (depth == 0 && group == 0x0028 && elem == 0x0008) saw_frames = true;
    if (depth == 0 && group == 0x3004 && elem == 0x000C) saw_grid_offsets = true;
    GdcmThrows fail{.group = group, .element = elem, .at = start};
    if (group == 0xFFFE && elem == 0xE0DD) {  // a sequence's end, outside a sequence
      if (enc == Encoding::kVr16) refuse("it has a sequence delimiter " + tag_text(group, elem) + " outside a sequence");
      if (enc != Encoding::kImplicit) {
        fail.parse = true;
        fail.invalid_vr = vr_before == "";
        fail.un_vr = vr_before == "UN";
        throw fail;
      }
    }
    if (group == 0xFFFE && elem == 0xE00D) {  // an item's end: a length GDCM ignores, but in VR16
      unsigned char l[4];
      need(l, 4);
      const uint32_t length = number(l, 4, be);
      if (enc == Encoding::kVr16 && length != 0) {
        // (VR16ExplicitDataElement keeps the length and reads it as a value of the VR the
        // element before left: fuzz-dicom, 14 MB from 1.4 KB)
        if (length == kUndefined || vr_before == "SQ")
          refuse("it has an item delimiter with a length GDCM reads as a value, at byte " + std::to_string(start));
        skip(length, group, elem);
        return Read::kItemEnd;
      }
      if (enc != Encoding::kVr16) vr_before = "";
      return Read::kItemEnd;
    }
    if (group == 0xFFFE && (elem == 0xE000 || elem == 0x0000))
      // (GDCM asserts on it in implicit VR, and reads it by guesswork in explicit VR)
      refuse("it has an item " + tag_text(group, elem) + " outside a sequence");
    if (group == 0xFFFF && elem == 0xFFFF)  // (GDCM's own end marker: it crashed on one, fuzz-dicom)
      refuse("it has an element (FFFF,FFFF), which is no DICOM tag");
    if (group == 0x00FF && elem == 0x4AA5) {  // GDCM takes the rest of the file as pixel data
      if (enc == Encoding::kVr16 || enc == Encoding::kImplicit) refuse("it has an element " + tag_text(group, elem) + " GDCM cannot read");
      in.seekg(0, std::ios::end);
      return Read::kEndOfFile;
    }

    std::string vr;  // "" when read without a VR (implicit)
    bool vr_invalid = false;
    uint32_t length = 0;
    if (enc != Encoding::kImplicit) {
      unsigned char v[2];
      need(v, 2);
      const VrKind kind = vr_kind(v[0], v[1]);
      if (kind == VrKind::kInvalid) {
        if (enc == Encoding::kExplicit) {
          fail.parse = true;
          fail.invalid_vr = true;
          throw fail;
        }
        vr_invalid = true;
        if (enc == Encoding::kGuess) in.seekg(-2, std::ios::cur);  // then read as implicit
      }
      if (!vr_invalid) vr = kind == VrKind::kKnown ? std::string{char(v[0]), char(v[1])} : "UN";
    }
    unsigned char l[6];
    if (vr_invalid && enc == Encoding::kVr16) {
      if (group == 0x7FE0 && elem == 0x0010) {  // 2 reserved bytes (GDCM asserts they are zero), 4-byte length
        need(l, 6);
        if (l[0] != 0 || l[1] != 0) refuse("its pixel data has an element header GDCM cannot read");
        length = number(l + 2, 4, be);
      } else {
        need(l, 2);
        length = number(l, 2, be);
      }
    } else if (vr.empty()) {
      need(l, 4);
      length = number(l, 4, be);
    } else if (long_form(vr)) {
      need(l, 6);
      length = number(l + 2, 4, be);
    } else {
      need(l, 2);
      length = number(l, 2, be);
    }
    vr_before = vr;
    if (depth == 0 && !vr.empty() && vr != "UN")
      if (const char* expected = image_attribute_vr(group, elem); expected && vr != expected)
        refuse("element " + tag_text(group, elem) + " has the value representation " + vr + " where DICOM has " +
               expected + " (GDCM's image reader asserts on it)");
    const bool implicit_read = enc == Encoding::kImplicit || (enc == Encoding::kGuess && vr_invalid);
    // GDCM's repairs of lengths some scanners wrote wrong: it then reads the shorter value.
    if (vr == "UL" && length == 6 && group == 0x0009) length = 4;
    if (implicit_read && length == 13 && !(group == 0x0008 && (elem == 0x0070 || elem == 0x0080))) length = 10;
    if (implicit_read && length == 0x31F031C && group == 0x031E && elem == 0x0324) length = 202;
    if (enc == Encoding::kVr16 && vr_invalid && group == 0 && elem == 0 && length == 0) {
      fail.parse = true;
      fail.invalid_vr = true;
      throw fail;
    }
    if (length == 0) return Read::kElement;

    const bool pixel_data = group == 0x7FE0 && elem == 0x0010;
    if (pixel_data && depth == 0) saw_pixel_data = true;
    if (vr == "SQ") {
      if (pixel_data) refuse("its pixel data has the value representation SQ");  // (GDCM asserts)
      sequence(length, enc, be, depth + 1);
      return Read::kElement;
    }
    if (length == kUndefined) {
      if (pixel_data) {
        // GDCM asserts on undefined-length pixel data in a syntax that does not encapsulate,
        // and on one whose VR is not OB or OW (also UN, read as explicit VR).
        if (native) refuse("its pixel data has an undefined length in the uncompressed transfer syntax " + syntax);
        if (!implicit_read && vr != "OB" && vr != "OW" && !(vr == "UN" && enc == Encoding::kExplicit))
          refuse("its pixel data has an undefined length and the value representation " + (vr.empty() ? "(none)" : vr));
        fragments(be);
        return Read::kElement;
      }
      if (implicit_read) {  // a sequence, read in implicit VR
        sequence(length, Encoding::kImplicit, be, depth + 1);
        return Read::kElement;
      }
      if (vr == "UN") {  // a sequence in implicit VR (CP 246)
        try {
          sequence(length, Encoding::kImplicit, be, depth + 1);
        } catch (const GdcmThrows&) {
          // (GDCM then reads the whole data set again in pre-CP-246 ways this walk does not follow)
          refuse("element " + tag_text(group, elem) + " (UN, undefined length) is not a sequence GDCM can read");
        }
        return Read::kElement;
      }
      if (enc == Encoding::kVr16) {
        fail.parse = true;
        fail.invalid_vr = vr_invalid;
        throw fail;
      }
      // (GDCM asserts on an undefined length of any other VR)
      refuse("element " + tag_text(group, elem) + " has an undefined length and the value representation " + vr);
    }
    if (depth == 0 && group == 0x0028 && length == 2 && length <= left()) {
      int64_t* first = elem == 0x0002 ? &samples_per_pixel : elem == 0x0100 ? &bits_allocated
                                                         : elem == 0x0101 ? &bits_stored : nullptr;
      if (first && *first < 0) {
        unsigned char v[2];
        need(v, 2);
        in.seekg(-2, std::ios::cur);
        *first = number(v, 2, be);
      }
    }
    if (depth == 0 && group == 0x3004 && elem == 0x000C && grid_offsets == 0 && length <= left()) {
      std::string value(std::min<uint32_t>(length, 1 << 20), '\0');
      in.read(value.data(), static_cast<std::streamsize>(value.size()));
      in.seekg(-static_cast<std::streamoff>(value.size()), std::ios::cur);
      grid_offsets = 1 + std::count(value.begin(), value.end(), '\\');
    }
    if (depth == 0 && group == 0x0008 && elem == 0x0016 && sop_class.empty() && length <= 256 && length <= left()) {
      std::string value(length, '\0');
      in.read(value.data(), length);
      in.seekg(-static_cast<std::streamoff>(length), std::ios::cur);
      sop_class = value.c_str();
      while (!sop_class.empty() && sop_class.back() == ' ') sop_class.pop_back();
    }
    skip(length, group, elem);
    odd_value = length % 2 == 1;
    return Read::kElement;
  }

  // GDCM asserts that an item's elements add up to an even length where it adds them up (see
  // lengths_added): there an odd number of values of odd length in one item is refused.
  void require_even_item(bool odd, uint64_t start) const {
    if (odd && lengths_added) refuse("a sequence item's elements add up to an odd length, at byte " + std::to_string(start));
  }

  // ---- Sequences, items, fragments ---------------------------------------------------------

  // The items of a sequence (GDCM's SequenceOfItems::Read), to its delimiter or its length.
  void sequence(uint32_t length, Encoding enc, bool be, int depth) {
    if (depth > kMaxDepth) refuse("nests sequences deeper than " + std::to_string(kMaxDepth) + " levels");
    if (length != kUndefined && length > left())
      refuse("it is truncated: a sequence claims " + std::to_string(length) + " bytes where " + std::to_string(left()) +
             " are left");
    const uint64_t start = pos();
    const bool added_before = lengths_added;
    lengths_added = added_before || length != kUndefined;
    while (length == kUndefined || pos() - start != length) {
      unsigned char h[8];
      need(h, 4);
      const uint32_t group = number(h, 2, be), elem = number(h + 2, 2, be);
      if (group == 0xFEFF && (elem == 0x00E0 || elem == 0xDDE0))
        refuse("it has a byte-swapped item " + tag_text(group, elem) + " in a sequence");
      if (group != 0xFFFE || (elem != 0xE000 && elem != 0xE0DD)) throw GdcmThrows{.group = group, .element = elem};
      need(h + 4, 4);
      const uint32_t item_length = number(h + 4, 4, be);
      if (elem == 0xE0DD) {
        if (length == kUndefined) break;
        // (GDCM skips one in a sequence of a defined length, asserting that its length is 0)
        if (item_length != 0) refuse("it has a sequence delimiter with a length, at byte " + std::to_string(pos() - 8));
        continue;
      }
      if (item_length == kUndefined)
        nested_to_delimiter(enc, be, depth);
      else
        nested_with_length(item_length, enc, be, depth);
      // GDCM throws a C string (not an exception class) when the items pass the length.
      if (length != kUndefined && pos() - start > length) throw GdcmThrows{.gives_up = true};
    }
    lengths_added = added_before;
  }

  // An item of undefined length: its elements to the item delimiter (DataSet::ReadNested).
  void nested_to_delimiter(Encoding enc, bool be, int depth) {
    if (depth > kMaxDepth) refuse("nests sequences deeper than " + std::to_string(kMaxDepth) + " levels");
    std::string vr_before;
    const uint64_t start = pos();
    bool odd = false;
    for (;;) {
      Read r;
      try {
        r = element(enc, be, depth, vr_before);
      } catch (const GdcmThrows& t) {
        if (t.parse && t.group == 0xFFFE && t.element == 0xE0DD) {  // the sequence ends the item too
          seek(t.at);
          return require_even_item(odd, start);
        }
        throw;
      }
      odd ^= odd_value;
      if (r == Read::kItemEnd) return require_even_item(odd, start);
      if (r == Read::kEndOfFile) refuse("it ends inside a sequence item, at byte " + std::to_string(file_size));
    }
  }

  // An item of a defined length (DataSet::ReadWithLength): its elements to its length. Where
  // they pass it GDCM repairs the length by guesswork: refused.
  void nested_with_length(uint32_t length, Encoding enc, bool be, int depth) {
    if (depth > kMaxDepth) refuse("nests sequences deeper than " + std::to_string(kMaxDepth) + " levels");
    if (length > left())
      refuse("it is truncated: an item claims " + std::to_string(length) + " bytes where " + std::to_string(left()) +
             " are left");
    const uint64_t start = pos();
    std::string vr_before;
    bool odd = false;
    const bool added_before = lengths_added;
    lengths_added = true;
    while (pos() - start != length) {
      Read r;
      try {
        r = element(enc, be, depth, vr_before);
      } catch (GdcmThrows& t) {
        t.parse = false;  // GDCM rethrows a parse failure in such an item as an exception ("Unhandled")
        throw;
      }
      odd ^= odd_value;
      if (r == Read::kEndOfFile) refuse("it ends inside a sequence item, at byte " + std::to_string(file_size));
      if (pos() - start > length)
        refuse("the elements of an item run past its length of " + std::to_string(length) + " bytes");
    }
    lengths_added = added_before;
    require_even_item(odd, start);
  }

  // Encapsulated pixel data as GDCM's SequenceOfFragments reads it: the basic offset table (an
  // item, read whole), then fragments to the sequence delimiter. At a header that is neither,
  // GDCM stops taking fragments and reads the data set on after it, except for the tags it
  // takes for a fragment length one to three bytes off, which it repairs by backtracking and
  // asserts on: refused.
  void fragments(bool be) {
    unsigned char h[8];
    need(h, 8);
    uint32_t group = number(h, 2, be), elem = number(h + 2, 2, be), length = number(h + 4, 4, be);
    if (group != 0xFFFE || elem != 0xE000) refuse("its encapsulated pixel data does not start with an item");
    if (length == kUndefined) refuse("its pixel data's offset table has an undefined length");
    skip(length, group, elem);
    for (bool first = true;; first = false) {
      need(h, 8);
      group = number(h, 2, be), elem = number(h + 2, 2, be), length = number(h + 4, 4, be);
      if (group == 0xFFFE && elem == 0xE0DD) {
        if (length != 0) refuse("its pixel data's sequence delimiter has a length");  // (GDCM asserts)
        return;
      }
      if (group == 0xFFFE && elem == 0xE000) {
        if (length == kUndefined) refuse("has a pixel data fragment of undefined length");
        if (first && detail::is_jpeg_syntax(syntax) && length <= left()) {
          // GDCM's JPEG codec asserts on any warning libjpeg gives while reading the first
          // fragment's header (fuzz-dicom: 1 byte before a marker).
          std::vector<unsigned char> head(std::min<uint32_t>(length, 1 << 16));
          need(head.data(), head.size());
          in.seekg(-static_cast<std::streamoff>(head.size()), std::ios::cur);
          if (const std::string warning = detail::jpeg_header_warning(head.data(), head.size()); !warning.empty())
            refuse("the JPEG stream of its pixel data " + warning);
        }
        skip(length, group, elem);
        continue;
      }
      if ((group == 0xDDFF && elem == 0x00E0) || (group == 0x00FF && (elem & 0xFF) == 0xE0) || group == 0xE000 ||
          ((group & 0xFF) == 0xE0 && (elem & 0xFF00) == 0))
        refuse("its pixel data has a fragment header " + tag_text(group, elem) + " GDCM repairs by guesswork");
      return;
    }
  }

  // ---- A data set, and GDCM's second readings ----------------------------------------------

  // The elements of a data set to the end of the file (DataSet::Read).
  void data_set(Encoding enc, bool be) {
    lengths_added = implicit_with_length && enc == Encoding::kImplicit;
    std::string vr_before;  // (GDCM's element starts with an invalid VR)
    while (element(enc, be, 0, vr_before) != Read::kEndOfFile) {
    }
  }

  // The data set from `start` as GDCM's Reader reads it: in `enc` and then, where that fails to
  // parse, the ways gdcmReader.cxx tries next. Every way GDCM takes is walked (each checks
  // the lengths it trusts); a way that ends in an exception ends GDCM's reading (no allocation
  // after it).
  void read_like_gdcm(uint64_t start, Encoding enc, bool be) {
    seek(start);
    try {
      data_set(enc, be);
      return;
    } catch (const GdcmThrows& t) {
      if (!t.parse || t.gives_up) return;  // GDCM gives up: Read() returns false
      if (enc == Encoding::kImplicit) return;
      if (t.un_vr) refuse("its data set has an element of VR UN GDCM reads only by guesswork, near byte " + std::to_string(t.at));
      if (t.group == 0xFEFF && t.element == 0x00E0) refuse("it has a byte-swapped item outside a sequence");  // (GDCM asserts)
      if (!t.invalid_vr) {
        if (be) return;
        return guess_from(start);  // "mixture of explicit/implicit": the whole data set again
      }
      if (t.group == 0xFFFE && t.element == 0xE0DD) refuse("it has a sequence delimiter outside a sequence");
      // An element whose VR bytes are not a VR: GDCM reads from it on (little endian, whatever
      // the syntax) with 2-byte lengths for such VRs, and where that fails, the whole data set
      // again with the VR guessed element by element.
      seek(t.at);
      try {
        data_set(Encoding::kVr16, false);
        return;
      } catch (const GdcmThrows& t2) {
        if (t2.gives_up) return;
      }
      guess_from(start);
    }
  }

  void guess_from(uint64_t start) {
    seek(start);
    try {
      data_set(Encoding::kGuess, false);
    } catch (const GdcmThrows&) {
      // GDCM gives up
    }
  }
};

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
