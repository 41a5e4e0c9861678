// The JPEG header warnings GDCM's codecs assert on, found before GDCM reads the stream.

#include "skelnav/io/jpeg_header_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace skelnav {
namespace {

using detail::is_jpeg_syntax;
using detail::jpeg_header_warning;
using Bytes = std::vector<unsigned char>;

Bytes segment(unsigned char marker, const Bytes& payload) {
  const size_t length = payload.size() + 2;  // (the length counts its own two bytes)
  Bytes s(4 + payload.size());
  s[0] = 0xFF;
  s[1] = marker;
  s[2] = static_cast<unsigned char>(length >> 8);
  s[3] = static_cast<unsigned char>(length & 0xFF);
  std::copy(payload.begin(), payload.end(), s.begin() + 4);
  return s;
}

Bytes jfif(unsigned char major) { return segment(0xE0, {'J', 'F', 'I', 'F', 0, major, 1, 0, 0, 1, 0, 1, 0, 0}); }
Bytes quant_table() { return segment(0xDB, Bytes(65, 1)); }
Bytes frame(unsigned char components) {
  Bytes p{8, 0, 4, 0, 5, components};  // precision 8, 4 rows, 5 columns
  for (unsigned char c = 1; c <= components; ++c) p.insert(p.end(), {c, 0x11, 0});
  return segment(0xC0, p);
}
Bytes adobe(unsigned char transform) { return segment(0xEE, {'A', 'd', 'o', 'b', 'e', 0, 100, 0, 0, 0, 0, transform}); }
Bytes scan() { return segment(0xDA, {1, 1, 0, 0, 63, 0}); }

Bytes stream(std::initializer_list<Bytes> parts) {
  Bytes s{0xFF, 0xD8};
  for (const Bytes& p : parts) s.insert(s.end(), p.begin(), p.end());
  s.insert(s.end(), {0x12, 0x34, 0xFF, 0xD9});  // entropy-coded data, EOI
  return s;
}

std::string warning_of(const Bytes& s) { return jpeg_header_warning(s.data(), s.size()); }

TEST(JpegHeaderCheck, CleanHeadersHaveNoWarning) {
  EXPECT_EQ(warning_of(stream({jfif(1), quant_table(), frame(1), scan()})), "");
  EXPECT_EQ(warning_of(stream({quant_table(), frame(3), adobe(1), scan()})), "");
  // Fill bytes 0xFF before a marker are allowed.
  Bytes filled = stream({jfif(1), quant_table(), frame(1), scan()});
  filled.insert(filled.begin() + 2, {0xFF, 0xFF});
  EXPECT_EQ(warning_of(filled), "");
  // What libjpeg refuses with an error is left to it.
  EXPECT_EQ(warning_of({0x00, 0x01, 0x02}), "");
  const Bytes cut = stream({jfif(1), quant_table()});
  EXPECT_EQ(warning_of(Bytes(cut.begin(), cut.begin() + 10)), "");
}

TEST(JpegHeaderCheck, StrayBytesBeforeAMarkerAreFound) {
  const Bytes jf = jfif(1);
  Bytes s = stream({jf, quant_table(), frame(1), scan()});
  s.insert(s.begin() + 2 + static_cast<long>(jf.size()), 0x07);  // one byte before the DQT marker
  EXPECT_EQ(warning_of(s), "has 1 stray byte before marker 0xDB");
  Bytes stuffed = stream({jf, quant_table(), frame(1), scan()});
  stuffed.insert(stuffed.begin() + 2 + static_cast<long>(jf.size()), {0xFF, 0x00});  // (two bytes discarded)
  EXPECT_EQ(warning_of(stuffed), "has 2 stray bytes before marker 0xDB");
}

TEST(JpegHeaderCheck, UnknownJfifVersionAndAdobeTransformAreFound) {
  EXPECT_EQ(warning_of(stream({jfif(2), quant_table(), frame(1), scan()})),
            "has a JFIF segment of version 2.1, where libjpeg knows version 1");
  EXPECT_NE(warning_of(stream({quant_table(), frame(3), adobe(5), scan()})).find("colour transform 5"),
            std::string::npos);
  EXPECT_EQ(warning_of(stream({quant_table(), frame(4), adobe(2), scan()})), "");
  EXPECT_EQ(warning_of(stream({jfif(1), quant_table(), frame(3), adobe(5), scan()})), "");  // (JFIF wins)
}

TEST(JpegHeaderCheck, JpegSyntaxesAreTheLibjpegOnes) {
  EXPECT_TRUE(is_jpeg_syntax("1.2.840.10008.1.2.4.50"));
  EXPECT_TRUE(is_jpeg_syntax("1.2.840.10008.1.2.4.57"));
  EXPECT_TRUE(is_jpeg_syntax("1.2.840.10008.1.2.4.70"));
  EXPECT_FALSE(is_jpeg_syntax("1.2.840.10008.1.2.4.80"));  // JPEG-LS
  EXPECT_FALSE(is_jpeg_syntax("1.2.840.10008.1.2.4.90"));  // JPEG 2000
  EXPECT_FALSE(is_jpeg_syntax("1.2.840.10008.1.2.1"));
  EXPECT_FALSE(is_jpeg_syntax("1.2.840.10008.1.2.4.100"));
}

}  // namespace
}  // namespace skelnav
