// NRRD headers ITK 5.2 reads wrong or silently: degenerate space directions (refused), no
// spacing at all (read at 1 mm, with a note), and voxel data shorter than the header
// promises (refused before any allocation, raw or gzip, attached or detached).

#include "skelnav/io/nrrd_header.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

std::string text_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A 4x3x2 uint8 NRRD with raw attached data and the given extra header lines.
std::string tiny_nrrd(const std::string& geometry_lines, size_t data_bytes = 24) {
  return "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 3 2\nencoding: raw\n" + geometry_lines + "\n" +
         std::string(data_bytes, '\x07');
}

std::string message_of(const fs::path& p) {
  try {
    read_scan(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(read without an error)";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Nrrd, DegenerateSpaceDirectionsAreRefused) {
  const fs::path dir = testing::scratch_dir();
  const std::string lps = "space: left-posterior-superior\n";
  write_text(dir / "ok.nrrd", tiny_nrrd(lps + "space directions: (0.5,0,0) (0,0.5,0) (0,0,2)\n"));
  EXPECT_EQ(read_scan(dir / "ok.nrrd").geometry.spacing_mm.z, 2.0);
  // Two identical rows (ITK 5.2 reads an identity matrix in their place, without a word).
  write_text(dir / "same.nrrd", tiny_nrrd(lps + "space directions: (1,0,0) (1,0,0) (0,0,1)\n"));
  std::string m = message_of(dir / "same.nrrd");
  EXPECT_TRUE(contains(m, "degenerate NRRD space directions")) << m;
  EXPECT_TRUE(contains(m, "axes 0 and 1 point along the same line")) << m;
  EXPECT_THROW(read_image_info(dir / "same.nrrd"), InputError);
  // Opposite vectors lie on one line too.
  write_text(dir / "opposite.nrrd", tiny_nrrd(lps + "space directions: (0,0,1) (0,1,0) (0,0,-3)\n"));
  EXPECT_TRUE(contains(message_of(dir / "opposite.nrrd"), "axes 0 and 2 point along the same line"));
  // A zero vector.
  write_text(dir / "zero.nrrd", tiny_nrrd(lps + "space directions: (1,0,0) (0,0,0) (0,0,1)\n"));
  m = message_of(dir / "zero.nrrd");
  EXPECT_TRUE(contains(m, "axis 1 has the vector (0,0,0), of length 0")) << m;
  // Three vectors in one plane.
  write_text(dir / "plane.nrrd", tiny_nrrd(lps + "space directions: (1,0,0) (0,1,0) (1,1,0)\n"));
  EXPECT_TRUE(contains(message_of(dir / "plane.nrrd"), "lie in one plane"));
}

TEST(Nrrd, ASpaceThatIsNoNrrdSpaceIsRefusedClearly) {
  const fs::path dir = testing::scratch_dir();
  const std::string dirs = "space directions: (1,0,0) (0,1,0) (0,0,1)\n";
  write_text(dir / "odd.nrrd", tiny_nrrd("space: left-posterior\n" + dirs));
  const std::string m = message_of(dir / "odd.nrrd");
  EXPECT_TRUE(contains(m, "\"left-posterior\", which is not a NRRD space")) << m;
  EXPECT_FALSE(contains(m, "itk")) << m;
  EXPECT_THROW(read_image_info(dir / "odd.nrrd"), InputError);
  // The names of the format, in any case, pass.
  for (const std::string space : {"RAS", "lps", "scanner-xyz", "3D-right-handed", "Left-Posterior-Superior"}) {
    write_text(dir / "named.nrrd", tiny_nrrd("space: " + space + "\n" + dirs));
    EXPECT_NO_THROW(read_image_info(dir / "named.nrrd")) << space;
  }
}

TEST(Nrrd, NoSpacingInTheHeaderIsReadAt1mmWithANote) {
  const fs::path dir = testing::scratch_dir();
  write_text(dir / "bare.nrrd", tiny_nrrd(""));
  const ScanAndNotes read = read_scan_and_notes(dir / "bare.nrrd");
  EXPECT_EQ(read.scan.geometry.spacing_mm.x, 1.0);
  ASSERT_EQ(read.notes.size(), 1u);
  EXPECT_TRUE(contains(read.notes[0], "note: no spacing in the header; 1 mm assumed")) << read.notes[0];
  EXPECT_EQ(read_image_info(dir / "bare.nrrd").notes, read.notes);
  // `skelnav info` shows it.
  const auto r = testing::run_cli("info --header-only '" + (dir / "bare.nrrd").string() + "'");
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "no spacing in the header; 1 mm assumed")) << r.output;
  // Spacings alone, or space directions, say it: no note.
  write_text(dir / "spacings.nrrd", tiny_nrrd("spacings: 0.7 0.7 2\n"));
  EXPECT_TRUE(read_scan_and_notes(dir / "spacings.nrrd").notes.empty());
  write_text(dir / "directions.nrrd",
             tiny_nrrd("space: left-posterior-superior\nspace directions: (0.7,0,0) (0,0.7,0) (0,0,2)\n"));
  EXPECT_TRUE(read_scan_and_notes(dir / "directions.nrrd").notes.empty());
}

// The first `bytes` of a file, as a cut download or copy leaves it.
void cut_to(const fs::path& from, const fs::path& to, size_t bytes) { write_text(to, text_of(from).substr(0, bytes)); }

// A random-looking float volume (so that gzip keeps it large).
ScalarVolume noise_volume() {
  Geometry g;
  g.dims = {20, 16, 12};
  ScalarVolume v(g);
  uint32_t state = 7;
  for (float& x : v.voxels) {
    state = state * 1664525u + 1013904223u;
    x = static_cast<float>(state >> 16);
  }
  return v;
}

TEST(Nrrd, VoxelDataShorterThanTheHeaderPromisesIsRefused) {
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = noise_volume();
  const uint64_t promised = static_cast<uint64_t>(v.voxels.size()) * 4;
  // Raw, attached: the header is followed by 100 bytes of the 15360 it promises.
  write_volume(v, dir / "raw.nrrd", {.compress = false});
  const std::string whole = text_of(dir / "raw.nrrd");
  const size_t header = whole.size() - promised;
  cut_to(dir / "raw.nrrd", dir / "raw-cut.nrrd", header + 100);
  std::string m = message_of(dir / "raw-cut.nrrd");
  EXPECT_TRUE(contains(m, "its voxel data holds 100 bytes where its header promises " + std::to_string(promised) +
                              " (3840 values of float32): the data ends early (a truncated file?)"))
      << m;
  // Raw, detached (.nhdr + .raw).
  write_volume(v, dir / "detached.nhdr", {.compress = false});
  fs::path data;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".raw") data = e.path();
  ASSERT_FALSE(data.empty());
  fs::resize_file(data, 1000);
  m = message_of(dir / "detached.nhdr");
  EXPECT_TRUE(contains(m, "(data file " + data.filename().string() + "): its voxel data holds 1000 bytes where its " +
                              "header promises " + std::to_string(promised)))
      << m;
  // Gzip, attached, cut in the middle of its stream.
  write_volume(v, dir / "gzip.nrrd", {.compress = true});
  const std::string gz = text_of(dir / "gzip.nrrd");
  ASSERT_NE(gz.find("encoding: gzip"), std::string::npos);
  cut_to(dir / "gzip.nrrd", dir / "gzip-cut.nrrd", gz.size() / 2);
  m = message_of(dir / "gzip-cut.nrrd");
  EXPECT_TRUE(contains(m, "its voxel data (after decompression) holds ") &&
              contains(m, " bytes where its header promises " + std::to_string(promised) +
                              " (3840 values of float32): its compressed stream is cut off before its end (a truncated file?)"))
      << m;
  // Gzip, detached (.nhdr + .raw.gz) cut.
  fs::create_directories(dir / "gz");
  write_volume(v, dir / "gz" / "detached.nhdr", {.compress = true});
  for (const auto& e : fs::directory_iterator(dir / "gz"))
    if (e.path().extension() == ".gz") data = e.path();
  fs::resize_file(data, fs::file_size(data) / 3);
  m = message_of(dir / "gz" / "detached.nhdr");
  EXPECT_TRUE(contains(m, "(after decompression) holds ") && contains(m, "a truncated file?")) << m;
  // Corrupt gzip data.
  std::string garbled = gz;
  for (size_t i = garbled.size() - 200; i < garbled.size() - 100; ++i) garbled[i] = static_cast<char>(i * 31);
  write_text(dir / "gzip-garbled.nrrd", garbled);
  EXPECT_THROW(read_scan(dir / "gzip-garbled.nrrd"), InputError);
  // Whole files still read.
  EXPECT_EQ(read_scan(dir / "raw.nrrd").voxels, v.voxels);
  EXPECT_EQ(read_scan(dir / "gzip.nrrd").voxels, v.voxels);
}

TEST(Nrrd, AHeaderPromisingTerabytesIsRefusedWithoutAllocatingThem) {
  // A damaged "sizes" line made the reader allocate what it promised ("out of memory", exit 1).
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = noise_volume();
  for (const bool compress : {false, true}) {
    SCOPED_TRACE(compress ? "gzip" : "raw");
    const fs::path path = dir / (compress ? "huge-gzip.nrrd" : "huge-raw.nrrd");
    write_volume(v, path, {.compress = compress});
    std::string text = text_of(path);
    const std::string sizes = "sizes: 20 16 12";
    ASSERT_NE(text.find(sizes), std::string::npos) << text.substr(0, 300);
    text.replace(text.find(sizes), sizes.size(), "sizes: 2000 1600 1200");  // 15 GB (below the 2^40 voxels refused at once)
    write_text(path, text);
    const std::string m = message_of(path);
    EXPECT_TRUE(contains(m, "holds 15360 bytes where its header promises 15360000000 (3840000000 values of "
                            "float32): the data ends early (a truncated file?)")) << m;
    const auto r = testing::run_cli("info '" + path.string() + "'");
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "a truncated file?")) << r.output;
  }
}

}  // namespace
}  // namespace skelnav
