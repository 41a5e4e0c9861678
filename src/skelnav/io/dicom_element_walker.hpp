#pragma once
// The element walker of dicom_length_check.hpp (io/ internal): a DICOM file's elements read as
// GDCM 3.0 reads them, every length GDCM will trust checked against the file before GDCM
// allocates it. dicom_length_check.cpp drives it (the meta group, a deflated data set, the image
// attributes GDCM's image reader asserts on); see dicom_length_check.hpp for the rules.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <istream>
#include <string>

#include "skelnav/core/error.hpp"

namespace skelnav::detail {

constexpr int kMaxDepth = 32;
constexpr uint32_t kUndefined = 0xFFFFFFFFu;

/// GDCM's known VRs (PS3.5 6.2), from a file's two bytes.
bool is_known_vr(unsigned char a, unsigned char b);
/// A VR whose length is 4 bytes after 2 reserved ones (GDCM's VR::VL32).
bool long_form(const std::string& vr);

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
  Read element(Encoding enc, bool be, int depth, std::string& vr_before);

  // GDCM asserts that an item's elements add up to an even length where it adds them up (see
  // lengths_added): there an odd number of values of odd length in one item is refused.
  void require_even_item(bool odd, uint64_t start) const;

  // ---- Sequences, items, fragments ---------------------------------------------------------

  // The items of a sequence (GDCM's SequenceOfItems::Read), to its delimiter or its length.
  void sequence(uint32_t length, Encoding enc, bool be, int depth);

  // An item of undefined length: its elements to the item delimiter (DataSet::ReadNested).
  void nested_to_delimiter(Encoding enc, bool be, int depth);

  // An item of a defined length (DataSet::ReadWithLength): its elements to its length. Where
  // they pass it GDCM repairs the length by guesswork: refused.
  void nested_with_length(uint32_t length, Encoding enc, bool be, int depth);

  // Encapsulated pixel data as GDCM's SequenceOfFragments reads it: the basic offset table (an
  // item, read whole), then fragments to the sequence delimiter. At a header that is neither,
  // GDCM stops taking fragments and reads the data set on after it, except for the tags it
  // takes for a fragment length one to three bytes off, which it repairs by backtracking and
  // asserts on: refused.
  void fragments(bool be);

  // ---- A data set, and GDCM's second readings ----------------------------------------------

  // The elements of a data set to the end of the file (DataSet::Read).
  void data_set(Encoding enc, bool be);

  // The data set from `start` as GDCM's Reader reads it: in `enc` and then, where that fails to
  // parse, the ways gdcmReader.cxx tries next. Every way GDCM takes is walked (each checks
  // the lengths it trusts); a way that ends in an exception ends GDCM's reading (no allocation
  // after it).
  void read_like_gdcm(uint64_t start, Encoding enc, bool be);

  void guess_from(uint64_t start);
};

}  // namespace skelnav::detail
