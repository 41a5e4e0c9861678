// A JPEG stream's header walked as libjpeg 6b walks it, for the warnings GDCM asserts on.

#include "skelnav/io/jpeg_header_check.hpp"

#include <cstdio>
#include <cstring>

namespace skelnav::detail {

bool is_jpeg_syntax(const std::string& uid) {
  const std::string prefix = "1.2.840.10008.1.2.4.";
  if (uid.compare(0, prefix.size(), prefix) != 0) return false;
  const std::string number = uid.substr(prefix.size());
  if (number.size() != 2 || number.find_first_not_of("0123456789") != std::string::npos) return false;
  const int n = std::stoi(number);
  return n >= 50 && n <= 70;
}

namespace {

std::string hex_marker(unsigned char code) {
  char text[8];
  std::snprintf(text, sizeof text, "0x%02X", code);
  return text;
}

}  // namespace

std::string jpeg_header_warning(const unsigned char* data, size_t n) {
  if (n < 2 || data[0] != 0xFF || data[1] != 0xD8) return {};  // (no SOI: libjpeg's error)
  size_t at = 2;
  bool jfif = false, adobe = false;
  int adobe_transform = 0, components = 0;
  for (;;) {
    // The next marker: bytes other than 0xFF before it are discarded with a warning, as are the
    // pairs 0xFF 0x00; fill bytes 0xFF are skipped.
    size_t discarded = 0;
    unsigned char code = 0;
    for (;;) {
      while (at < n && data[at] != 0xFF) ++at, ++discarded;
      while (at < n && data[at] == 0xFF) ++at;
      if (at >= n) return {};  // (cut short: libjpeg's error, or beyond what was read)
      code = data[at++];
      if (code != 0) break;
      discarded += 2;
    }
    if (discarded > 0)
      return "has " + std::to_string(discarded) + " stray byte" + (discarded == 1 ? "" : "s") + " before marker " +
             hex_marker(code);
    if (code == 0xDA) break;                                     // SOS: the header ends
    if (code == 0xD9 || code == 0xD8) return {};                 // EOI, a second SOI: libjpeg's errors
    if ((code >= 0xD0 && code <= 0xD7) || code == 0x01) continue;  // RSTn, TEM: no segment
    if (at + 2 > n) return {};
    const size_t length = (size_t{data[at]} << 8) | data[at + 1];
    if (length < 2) return {};  // (libjpeg's error)
    const unsigned char* segment = data + at + 2;
    const size_t segment_bytes = length - 2;
    const bool whole = at + length <= n;
    if (code >= 0xC0 && code <= 0xCF && code != 0xC4 && code != 0xC8 && code != 0xCC && whole && segment_bytes >= 6)
      components = segment[5];  // SOFn: precision, height, width, components
    if (code == 0xE0 && whole && segment_bytes >= 14 && std::memcmp(segment, "JFIF\0", 5) == 0) {
      jfif = true;
      if (segment[5] != 1)
        return "has a JFIF segment of version " + std::to_string(segment[5]) + "." + std::to_string(segment[6]) +
               ", where libjpeg knows version 1";
    }
    if (code == 0xEE && whole && segment_bytes >= 12 && std::memcmp(segment, "Adobe", 5) == 0) {
      adobe = true;
      adobe_transform = segment[11];
    }
    at += length;
  }
  // The colour space libjpeg infers at the first scan (default_decompress_parms).
  if (!jfif && adobe && ((components == 3 && adobe_transform > 1) ||
                         (components == 4 && adobe_transform != 0 && adobe_transform != 2)))
    return "has an Adobe segment with the colour transform " + std::to_string(adobe_transform) +
           ", which libjpeg does not know for " + std::to_string(components) + " components";
  return {};
}

}  // namespace skelnav::detail
