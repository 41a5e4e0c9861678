// The element walker (dicom_element_walker.hpp). Sections: the value representations as GDCM
// tells them; one element; sequences, items, fragments; a data set and GDCM's second readings.

#include "skelnav/io/dicom_element_walker.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "skelnav/io/jpeg_header_check.hpp"

namespace skelnav::detail {

// ---- Value representations, as GDCM tells them from a file's two bytes ---------------------

bool is_known_vr(unsigned char a, unsigned char b) {
  static constexpr const char* kVrs[] = {"AE", "AS", "AT", "CS", "DA", "DS", "DT", "FD", "FL", "IS", "LO", "LT",
                                         "OB", "OD", "OF", "OL", "OV", "OW", "PN", "SH", "SL", "SQ", "SS", "ST",
                                         "SV", "TM", "UC", "UI", "UL", "UN", "UR", "US", "UT", "UV"};
  for (const char* vr : kVrs)
    if (vr[0] == a && vr[1] == b) return true;
  return false;
}

// A VR whose length is 4 bytes after 2 reserved ones (GDCM's VR::VL32).
bool long_form(const std::string& vr) {
  for (const char* v : {"OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV", "UC", "UN", "UR", "UT", "UV"})
    if (vr == v) return true;
  return false;
}

namespace {

// GDCM's VR::GetVRTypeFromFile: one DICOM defines (PS3.5 6.2); else, when both bytes are
// printable (0x20..0x7E), "UN" (a VR newer than GDCM, read with a 4-byte length); else invalid.
enum class VrKind { kKnown, kUnknownPrintable, kInvalid };

VrKind vr_kind(unsigned char a, unsigned char b) {
  if (is_known_vr(a, b)) return VrKind::kKnown;
  if (a >= 0x20 && a <= 0x7E && b >= 0x20 && b <= 0x7E) return VrKind::kUnknownPrintable;
  return VrKind::kInvalid;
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

}  // namespace

// One element at the current position, read as GDCM reads it with `enc`. Sequences and
// encapsulated pixel data are walked to their ends. `vr_before`: the VR GDCM's reused element
// still holds from the one before (a parse failure reports it); updated.
Walker::Read Walker::element(Encoding enc, bool be, int depth, std::string& vr_before) {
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
void Walker::require_even_item(bool odd, uint64_t start) const {
  if (odd && lengths_added) refuse("a sequence item's elements add up to an odd length, at byte " + std::to_string(start));
}

// The items of a sequence (GDCM's SequenceOfItems::Read), to its delimiter or its length.
void Walker::sequence(uint32_t length, Encoding enc, bool be, int depth) {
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
void Walker::nested_to_delimiter(Encoding enc, bool be, int depth) {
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
void Walker::nested_with_length(uint32_t length, Encoding enc, bool be, int depth) {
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
void Walker::fragments(bool be) {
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

// The elements of a data set to the end of the file (DataSet::Read).
void Walker::data_set(Encoding enc, bool be) {
  lengths_added = implicit_with_length && enc == Encoding::kImplicit;
  std::string vr_before;  // (GDCM's element starts with an invalid VR)
  while (element(enc, be, 0, vr_before) != Read::kEndOfFile) {
  }
}

// The data set from `start` as GDCM's Reader reads it: in `enc` and then, where that fails to
// parse, the ways gdcmReader.cxx tries next. Every way GDCM takes is walked (each checks
// the lengths it trusts); a way that ends in an exception ends GDCM's reading (no allocation
// after it).
void Walker::read_like_gdcm(uint64_t start, Encoding enc, bool be) {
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

void Walker::guess_from(uint64_t start) {
  seek(start);
  try {
    data_set(Encoding::kGuess, false);
  } catch (const GdcmThrows&) {
    // GDCM gives up
  }
}

}  // namespace skelnav::detail
