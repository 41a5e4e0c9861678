#pragma once
// What libjpeg would warn about while it reads the header of a DICOM file's JPEG stream (io/
// internal). GDCM's JPEG codecs assert on any warning there (JPEGBITSCodec::GetHeaderInfo: a
// fuzzed file with one stray byte before a marker aborted `skelnav info`), so such a file is
// refused before GDCM reads it. The header is walked as libjpeg 6b reads it: markers from SOI
// to the first SOS, each segment skipped by its length. The warnings: bytes between a segment's
// end and the next marker ("Corrupt JPEG data: N extraneous bytes before marker"), a JFIF
// segment whose major version is not 1, an Adobe segment's colour transform that libjpeg does not
// know for the stream's components. What libjpeg refuses with an error (no SOI, a marker it does
// not know, a stream cut short) is left to it: GDCM then fails cleanly.

#include <cstddef>
#include <string>

namespace skelnav::detail {

/// Whether a transfer syntax UID is one of the JPEG syntaxes (1.2.840.10008.1.2.4.50 to .70)
/// that GDCM decodes with its libjpeg-based codecs.
bool is_jpeg_syntax(const std::string& uid);

/// The first warning libjpeg would give on the header of the JPEG stream data[0, n) (the start
/// of the first pixel data fragment), in words for a message ("has 1 stray byte before marker
/// 0xDB"); empty when none.
std::string jpeg_header_warning(const unsigned char* data, size_t n);

}  // namespace skelnav::detail
