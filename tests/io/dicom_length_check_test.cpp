// The walk of a DICOM file's elements before GDCM reads it (issue 28): files written byte by
// byte here, each the smallest case of one way GDCM reads an element, and GDCM's own reading of
// the ones the walk lets through.

#include "skelnav/io/dicom_length_check.hpp"

#include <gdcmReader.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>

#include "skelnav/core/error.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string le16(uint32_t v) { return {char(v & 0xFF), char((v >> 8) & 0xFF)}; }
std::string le32(uint32_t v) { return le16(v & 0xFFFF) + le16(v >> 16); }
std::string tag(uint16_t group, uint16_t element) { return le16(group) + le16(element); }

// An explicit VR element: a 2-byte length, or 2 reserved bytes and a 4-byte length (`long_form`).
std::string explicit_element(uint16_t group, uint16_t element, const std::string& vr, const std::string& value,
                             bool long_form = false) {
  if (long_form) return tag(group, element) + vr + le16(0) + le32(static_cast<uint32_t>(value.size())) + value;
  return tag(group, element) + vr + le16(static_cast<uint32_t>(value.size())) + value;
}

// A Part 10 file: preamble, "DICM", a file meta group naming `syntax`, then `data_set`.
std::string part10(const std::string& syntax, const std::string& data_set) {
  std::string uid = syntax;
  if (uid.size() % 2) uid += '\0';
  const std::string meta = explicit_element(0x0002, 0x0010, "UI", uid);
  return std::string(128, '\0') + "DICM" + explicit_element(0x0002, 0x0000, "UL", le32(static_cast<uint32_t>(meta.size()))) +
         meta + data_set;
}

constexpr const char* kExplicitLittle = "1.2.840.10008.1.2.1";
constexpr const char* kDeflated = "1.2.840.10008.1.2.1.99";

const std::string kCharset = explicit_element(0x0008, 0x0005, "CS", "ISO_IR 100");

std::string refusal(const fs::path& path) {
  try {
    require_dicom_lengths_within_file(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool gdcm_reads(const fs::path& path) {
  gdcm::Reader reader;
  reader.SetFileName(path.c_str());
  return reader.Read();
}

class DicomLengthCheck : public ::testing::Test {
 protected:
  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }

 private:
  const fs::path dir_ = testing::scratch_dir();
};

TEST_F(DicomLengthCheck, AWellFormedFileIsLetThrough) {
  const auto path = write("plain.dcm", part10(kExplicitLittle, kCharset + explicit_element(0x0010, 0x0010, "PN", "DOE^J ")));
  EXPECT_EQ(refusal(path), "");
  EXPECT_TRUE(gdcm_reads(path));
}

// The seed-31 class (fuzz-dicom): VR bytes that are not a VR (not printable). GDCM reads on
// from that element with 2-byte lengths, and where that fails, the whole data set again with
// the VR guessed element by element: there the element's VR and length bytes are one 4-byte
// length, 1 GB here.
TEST_F(DicomLengthCheck, AnInvalidVrIsWalkedAsGdcmReadsItAgain) {
  const std::string bad = tag(0x0008, 0x0008) + std::string("\x01\x00", 2) + le16(0x4000);
  EXPECT_NE(refusal(write("invalid-vr.dcm", part10(kExplicitLittle, kCharset + bad + std::string(8, '\0')))), "");

  // The same element with a length the file has: GDCM reads it (VR16), and so does the walk.
  const std::string fine = tag(0x0008, 0x0008) + std::string("\x01\x00", 2) + le16(4) + "ABCD";
  const auto ok = write("invalid-vr-short.dcm", part10(kExplicitLittle, kCharset + fine + explicit_element(0x0010, 0x0010, "PN", "DOE^J ")));
  EXPECT_EQ(refusal(ok), "");
  EXPECT_TRUE(gdcm_reads(ok));
}

// GDCM reads a printable VR it does not know ("ZZ") as UN: 2 reserved bytes, a 4-byte length.
TEST_F(DicomLengthCheck, AnUnknownPrintableVrHasAFourByteLength) {
  const std::string zz = tag(0x0009, 0x1010) + "ZZ" + le16(0) + le32(0x40000000u) + std::string(8, '\0');
  const std::string message = refusal(write("zz.dcm", part10(kExplicitLittle, kCharset + zz)));
  EXPECT_NE(message.find("claims 1073741824 bytes"), std::string::npos) << message;

  const auto ok = write("zz-short.dcm", part10(kExplicitLittle, kCharset + explicit_element(0x0009, 0x1010, "ZZ", "ABCD", true)));
  EXPECT_EQ(refusal(ok), "");
  EXPECT_TRUE(gdcm_reads(ok));
}

// GDCM asserts on these (fuzz-dicom): a sequence in the file meta group; an undefined length
// of a VR that is neither SQ nor UN outside the pixel data; a sequence delimiter with a length
// in a sequence of a defined length.
TEST_F(DicomLengthCheck, WhatGdcmAssertsOnIsRefused) {
  std::string meta_sq = std::string(128, '\0') + "DICM" + tag(0x0002, 0x0000) + "SQ" + le16(0) + le32(8) +
                        tag(0xFFFE, 0xE000) + le32(0);
  EXPECT_NE(refusal(write("meta-sq.dcm", meta_sq)).find("sequence"), std::string::npos);

  const std::string ob = tag(0x0009, 0x1010) + "OB" + le16(0) + le32(0xFFFFFFFFu) + tag(0xFFFE, 0xE0DD) + le32(0);
  EXPECT_NE(refusal(write("undefined-ob.dcm", part10(kExplicitLittle, kCharset + ob))).find("undefined length"),
            std::string::npos);

  // (GDCM's own end marker as a tag: it crashed reading one of undefined length)
  const std::string end = tag(0xFFFF, 0xFFFF) + "UN" + le16(0) + le32(0xFFFFFFFFu) + tag(0xFFFE, 0xE0DD) + le32(0);
  EXPECT_NE(refusal(write("ffff.dcm", part10(kExplicitLittle, kCharset + end))).find("(FFFF,FFFF)"), std::string::npos);

  // (a sequence delimiter with a length, in a sequence of a defined length)
  const std::string sq = tag(0x0008, 0x1111) + "SQ" + le16(0) + le32(8) + tag(0xFFFE, 0xE0DD) + le32(4);
  EXPECT_NE(refusal(write("delimiter-length.dcm", part10(kExplicitLittle, kCharset + sq))).find("delimiter with a length"),
            std::string::npos);
}

// A deflated data set is inflated and walked: its element claims 1 GB of a 38-byte data set.
TEST_F(DicomLengthCheck, ADeflatedDataSetIsWalkedInflated) {
  const unsigned char deflated[] = {0xe3, 0x60, 0x60, 0x65, 0x70, 0x0e, 0xe6, 0x62, 0xf0, 0x0c, 0xf6,
                                    0x8f, 0xf7, 0x0c, 0x52, 0x30, 0x34, 0x30, 0xe0, 0x64, 0x10, 0x10,
                                    0xf0, 0x77, 0x62, 0x00, 0x01, 0x07, 0x06, 0x28, 0x00, 0x00};
  const std::string data(reinterpret_cast<const char*>(deflated), sizeof deflated);
  const std::string message = refusal(write("deflated.dcm", part10(kDeflated, data)));
  EXPECT_NE(message.find("claims 1073741824 bytes where 8 are left"), std::string::npos) << message;
}

// Fuzz seed 31's 583-byte file: GDCM takes the transfer syntax UID to its first NUL, here
// implicit VR little endian with bytes after the NUL. The walk, which kept them, did not know
// the syntax, and GDCM allocated the 1.9 GB an implicit element claimed.
TEST_F(DicomLengthCheck, TheTransferSyntaxEndsAtItsFirstNul) {
  const std::string uid = std::string("1.2.840.10008.1.2") + '\0' + "\x08\x00junk!";
  std::string file = part10(uid, tag(0x0000, 0x2D43) + le32(0x70000854u) + std::string(16, '\0'));
  const std::string message = refusal(write("nul-in-syntax.dcm", file));
  EXPECT_NE(message.find("claims 1879050324 bytes"), std::string::npos) << message;
}

// GDCM asserts where the file ends after the meta group (fuzz seed 32, 272 bytes).
TEST_F(DicomLengthCheck, AFileOfAMetaGroupAloneIsRefused) {
  const std::string message = refusal(write("meta-only.dcm", part10(kExplicitLittle, "")));
  EXPECT_NE(message.find("no data set"), std::string::npos) << message;
}

// A meta group with two transfer syntaxes: GDCM keeps the first (fuzz-dicom: 839 MB).
TEST_F(DicomLengthCheck, TheFirstTransferSyntaxCounts) {
  std::string file = part10(kExplicitLittle, explicit_element(0x0002, 0x0010, "UI", "1.2.840.") + kCharset +
                                                 tag(0x0009, 0x1010) + "OB" + le16(0) + le32(0x40000000u) +
                                                 std::string(8, '\0'));
  const std::string message = refusal(write("two-syntaxes.dcm", file));
  EXPECT_NE(message.find("claims 1073741824 bytes"), std::string::npos) << message;
}

// Encapsulated pixel data: at a header that is neither a fragment nor the delimiter GDCM stops
// taking fragments and reads the data set on after it (fuzz-dicom: 1.1 GB claimed after it).
TEST_F(DicomLengthCheck, AfterAFragmentHeaderThatIsNotAnItemTheDataSetGoesOn) {
  const std::string pixels = tag(0x7FE0, 0x0010) + "OB" + le16(0) + le32(0xFFFFFFFFu) + tag(0xFFFE, 0xE000) + le32(0) +
                             tag(0x0000, 0x0000) + le32(0);
  const std::string after = tag(0x7FE1, 0x0010) + "OB" + le16(0) + le32(0x40000000u) + std::string(8, '\0');
  const std::string message = refusal(write("fragments.dcm", part10("1.2.840.10008.1.2.4.50", kCharset + pixels + after)));
  EXPECT_NE(message.find("(7FE1,0010) claims 1073741824 bytes"), std::string::npos) << message;
}

// GDCM's VR16 reading keeps an item delimiter's length and reads that many bytes as a value
// (fuzz-dicom: 14 MB from 1.4 KB).
TEST_F(DicomLengthCheck, AnItemDelimiterWithALengthInVr16IsAValue) {
  const std::string invalid = tag(0x0008, 0x0008) + std::string("\0\0", 2) + le16(0);
  const std::string sequence = tag(0x0008, 0x1111) + "SQ" + le16(0) + le32(0xFFFFFFFFu) + tag(0xFFFE, 0xE000) +
                               le32(0xFFFFFFFFu) + explicit_element(0x0008, 0x0100, "SH", "AB") + tag(0xFFFE, 0xE00D) +
                               le32(0x01000000u) + tag(0xFFFE, 0xE0DD) + le32(0);
  const std::string message = refusal(write("vr16-delimiter.dcm", part10(kExplicitLittle, kCharset + invalid + sequence)));
  EXPECT_NE(message.find("(FFFE,E00D) claims 16777216 bytes"), std::string::npos) << message;
}

// GDCM asserts that an item's lengths add up to an even number where it adds them up: in a
// sequence of a defined length, not in one of undefined length (fuzz-dicom; the undefined one
// is pydicom's nested_priv_SQ.dcm, which GDCM reads).
TEST_F(DicomLengthCheck, AnItemOfOddLengthIsRefusedWhereGdcmAddsItUp) {
  const std::string item = tag(0xFFFE, 0xE000) + le32(0xFFFFFFFFu) + explicit_element(0x0008, 0x0100, "SH", "Nested SQ") +
                           tag(0xFFFE, 0xE00D) + le32(0);
  const std::string defined = tag(0x0008, 0x1111) + "SQ" + le16(0) + le32(static_cast<uint32_t>(item.size())) + item;
  const std::string undefined = tag(0x0008, 0x1111) + "SQ" + le16(0) + le32(0xFFFFFFFFu) + item + tag(0xFFFE, 0xE0DD) + le32(0);
  const std::string message = refusal(write("odd-defined.dcm", part10(kExplicitLittle, kCharset + defined)));
  EXPECT_NE(message.find("odd length"), std::string::npos) << message;
  const auto ok = write("odd-undefined.dcm", part10(kExplicitLittle, kCharset + undefined));
  EXPECT_EQ(refusal(ok), "");
  EXPECT_TRUE(gdcm_reads(ok));
}

// GDCM's image reader asserts on a file whose meta group declares a known object that is not
// an image (a structured report) when its data set has no SOP Class UID (fuzz-dicom, 494 bytes).
TEST_F(DicomLengthCheck, ANonImageWithoutItsOwnSopClassIsRefused) {
  const auto with_class = [](const std::string& data_set) {
    const std::string sr = std::string("1.2.840.10008.5.1.4.1.1.88.11") + '\0';
    const std::string meta = explicit_element(0x0002, 0x0002, "UI", sr) +
                             explicit_element(0x0002, 0x0010, "UI", std::string(kExplicitLittle) + '\0');
    return std::string(128, '\0') + "DICM" +
           explicit_element(0x0002, 0x0000, "UL", le32(static_cast<uint32_t>(meta.size()))) + meta + data_set;
  };
  const std::string message = refusal(write("sr.dcm", with_class(kCharset)));
  EXPECT_NE(message.find("not an image's"), std::string::npos) << message;
  const std::string sop = explicit_element(0x0008, 0x0016, "UI", std::string("1.2.840.10008.5.1.4.1.1.88.11") + '\0');
  EXPECT_EQ(refusal(write("sr-with-class.dcm", with_class(kCharset + sop))), "");
}

// GDCM's image reader asserts on an RT dose with frame offsets (3004,000C) but no Number of
// Frames (0028,0008), which a dose of one frame may leave out (pydicom's rtdose_1frame.dcm;
// fuzz-dicom), and on one with fewer than 2 offsets.
TEST_F(DicomLengthCheck, AnRtDoseWithoutNumberOfFramesIsRefused) {
  const std::string sop = explicit_element(0x0008, 0x0016, "UI", std::string("1.2.840.10008.5.1.4.1.1.481.2") + '\0');
  // A 2x2 uint16 image, its frames pointed at by (0028,0009) as a dose's are.
  const std::string image =
      explicit_element(0x0028, 0x0002, "US", le16(1)) + explicit_element(0x0028, 0x0004, "CS", "MONOCHROME2 ");
  const std::string pointer = explicit_element(0x0028, 0x0009, "AT", le16(0x3004) + le16(0x000C));
  const std::string layout = explicit_element(0x0028, 0x0010, "US", le16(2)) + explicit_element(0x0028, 0x0011, "US", le16(2)) +
                             explicit_element(0x0028, 0x0100, "US", le16(16)) + explicit_element(0x0028, 0x0101, "US", le16(16)) +
                             explicit_element(0x0028, 0x0102, "US", le16(15)) + explicit_element(0x0028, 0x0103, "US", le16(0));
  const std::string offsets = explicit_element(0x3004, 0x000C, "DS", "0\\1 ");
  const std::string pixels = offsets + explicit_element(0x7FE0, 0x0010, "OW", std::string(8, '\0'), true);
  const std::string message = refusal(write("dose.dcm", part10(kExplicitLittle, kCharset + sop + image + pointer + layout + pixels)));
  EXPECT_NE(message.find("Number of Frames"), std::string::npos) << message;
  const std::string frames = explicit_element(0x0028, 0x0008, "IS", "1 ");
  const auto ok = write("dose-frames.dcm", part10(kExplicitLittle, kCharset + sop + image + frames + pointer + layout + pixels));
  EXPECT_EQ(refusal(ok), "");
  EXPECT_TRUE(gdcm_reads(ok));
  // (and one offset only: GDCM reads the second)
  const std::string one = explicit_element(0x3004, 0x000C, "DS", "0 ");
  const std::string pixels1 = one + explicit_element(0x7FE0, 0x0010, "OW", std::string(8, '\0'), true);
  const auto one_offset = write("dose-one-offset.dcm", part10(kExplicitLittle, kCharset + sop + image + frames + pointer + layout + pixels1));
  EXPECT_NE(refusal(one_offset).find("fewer than 2"), std::string::npos);
}

// GDCM's image reader asserts where an image attribute it reads has another explicit VR than
// the dictionary's (fuzz seeds 44 and 45: SamplesPerPixel as AS, HighBit as another).
TEST_F(DicomLengthCheck, AnImageAttributeOfAnotherVrIsRefused) {
  const std::string samples = explicit_element(0x0028, 0x0002, "AS", le16(1));
  const std::string message = refusal(write("samples-as.dcm", part10(kExplicitLittle, kCharset + samples)));
  EXPECT_NE(message.find("(0028,0002) has the value representation AS where DICOM has US"), std::string::npos) << message;
  // (and a Samples per Pixel GDCM asserts on: fuzz seeds 46 and 47)
  const std::string two = explicit_element(0x0028, 0x0002, "US", le16(2));
  EXPECT_NE(refusal(write("samples-2.dcm", part10(kExplicitLittle, kCharset + two))).find("Samples per Pixel"),
            std::string::npos);
  const std::string as_un = explicit_element(0x0028, 0x0002, "UN", le16(1), true);
  EXPECT_EQ(refusal(write("samples-un.dcm", part10(kExplicitLittle, kCharset + as_un))), "");
}

// A transfer syntax GDCM does not know: it reads no further than the meta group, so neither
// does the walk (the data set's bytes are then not DICOM's business).
TEST_F(DicomLengthCheck, AnUnknownTransferSyntaxEndsTheWalk) {
  const std::string huge = tag(0x0009, 0x1010) + "OB" + le16(0) + le32(0x40000000u);
  const auto path = write("unknown-syntax.dcm", part10("1.2.840.10008.99.1", huge));
  EXPECT_EQ(refusal(path), "");
  EXPECT_FALSE(gdcm_reads(path));
}

}  // namespace
}  // namespace skelnav
