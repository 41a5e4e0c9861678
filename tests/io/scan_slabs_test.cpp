// Reading a scan slab by slab (scan_slabs.hpp) gives read_scan's and read_labels' values, in
// every format and encoding, for slabs of 1 slice, 7 slices and the whole scan; a truncated or
// corrupt file is refused with read_scan's message.

#include "skelnav/io/scan_slabs.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <functional>
#include <fstream>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

Geometry slab_grid() {
  Geometry g;
  g.dims = {9, 6, 17};
  g.spacing_mm = {0.7, 0.9, 2.5};
  g.origin_mm = {-5, 3, 40};
  return g;
}

ScalarVolume values(const Geometry& g) {
  ScalarVolume v(g);
  uint32_t state = 99;  // values that do not compress to nothing
  for (float& x : v.voxels) {
    state = state * 1664525u + 1013904223u;
    x = static_cast<float>(state >> 22) - 512.0f;
  }
  return v;
}

template <class T, class Read>
std::vector<T> gathered(const Geometry& g, int64_t slab, Read read) {
  std::vector<T> out;
  int64_t next = 0;
  read({.slab_slices = slab}, [&](int64_t k0, int64_t slices, const T* v) {
    EXPECT_EQ(k0, next);
    EXPECT_EQ(slices, std::min(slab, g.dims[2] - k0));
    next = k0 + slices;
    out.insert(out.end(), v, v + slices * g.dims[0] * g.dims[1]);
  });
  EXPECT_EQ(next, g.dims[2]);
  return out;
}

void expect_slabs_read_as_a_whole(const fs::path& file) {
  const ScalarVolume whole = read_scan(file);
  const ImageInfo info = read_image_info(file);
  for (const int64_t slab : {int64_t{1}, int64_t{7}, whole.geometry.dims[2]}) {
    SCOPED_TRACE(file.filename().string() + ", slabs of " + std::to_string(slab));
    const auto floats = gathered<float>(whole.geometry, slab, [&](const SlabReadOptions& o, const auto& visit) {
      read_scan_slabs(info, {}, o, visit);
    });
    EXPECT_EQ(floats, whole.voxels);
    if (!stores_integers(info)) continue;
    const LabelVolume labels = read_labels(file);
    const auto ints = gathered<int64_t>(whole.geometry, slab, [&](const SlabReadOptions& o, const auto& visit) {
      read_label_slabs(info, {}, o, visit);
    });
    EXPECT_EQ(ints, labels.voxels);
  }
}

TEST(ScanSlabs, EveryFormatGivesReadScansValues) {
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = values(slab_grid());
  MaskVolume m(v.geometry, 0);
  for (size_t i = 0; i < m.voxels.size(); ++i) m.voxels[i] = static_cast<uint8_t>(static_cast<int>(v.voxels[i]) & 3);
  for (const std::string ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"})
    for (const bool compress : {false, true}) {
      const std::string stem = std::string(compress ? "z" : "raw");
      write_volume(v, dir / ("scan-" + stem + ext), {.compress = compress});
      write_volume(m, dir / ("mask-" + stem + ext), {.compress = compress});
      expect_slabs_read_as_a_whole(dir / ("scan-" + stem + ext));
      expect_slabs_read_as_a_whole(dir / ("mask-" + stem + ext));
    }
}

// A DICOM series a slab's files at a time (dicom_series.hpp): the values of the whole read, as
// floats (HU) and as exact integers, on one thread or two.
TEST(ScanSlabs, DicomSeriesSlabsAreTheWholeSeries) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const fs::path folder = testing::shared_data("lidc-idri-0314-chest-ct/dicom");
  const ScalarVolume whole = read_scan(folder);
  const ImageInfo info = read_image_info(folder);
  ASSERT_TRUE(stores_integers(info)) << info.component_type;
  RunContext one;
  one.threads = 1;
  for (const int64_t slab : {int64_t{1}, int64_t{7}}) {
    SCOPED_TRACE("slabs of " + std::to_string(slab));
    const auto floats = gathered<float>(whole.geometry, slab, [&](const SlabReadOptions& o, const auto& visit) {
      read_scan_slabs(info, {}, o, visit, slab == 1 ? one : RunContext{});
    });
    EXPECT_TRUE(floats == whole.voxels);
  }
  const LabelVolume labels = read_labels(folder);
  const auto ints = gathered<int64_t>(whole.geometry, 7, [&](const SlabReadOptions& o, const auto& visit) {
    read_label_slabs(info, {}, o, visit);
  });
  EXPECT_TRUE(ints == labels.voxels);
}

// Big-endian int16 in bzip2, hex and ascii NRRDs (encodings write_volume does not write).
TEST(ScanSlabs, NrrdEncodingsAndByteOrder) {
  const fs::path dir = testing::scratch_dir();
  const Geometry g = slab_grid();
  const ScalarVolume v = values(g);
  std::string big;
  for (const float x : v.voxels) {
    const auto s = static_cast<uint16_t>(static_cast<int16_t>(x));
    big += static_cast<char>(s >> 8);
    big += static_cast<char>(s & 0xff);
  }
  const std::string header = "NRRD0004\ntype: int16\ndimension: 3\nspace: left-posterior-superior\nsizes: 9 6 17\n"
                             "space directions: (0.7,0,0) (0,0.9,0) (0,0,2.5)\nspace origin: (-5,3,40)\n";
  std::ofstream(dir / "big.raw", std::ios::binary) << big;
  std::ofstream(dir / "big.nhdr") << header << "encoding: raw\nendian: big\ndata file: big.raw\n";
  std::string hex;
  for (const unsigned char c : big) {
    const char* digits = "0123456789abcdef";
    hex += digits[c >> 4];
    hex += digits[c & 15];
    hex += hex.size() % 60 == 0 ? "\n" : "";
  }
  std::ofstream(dir / "hex.nrrd", std::ios::binary) << header << "encoding: hex\nendian: big\n\n" << hex;
  std::string ascii;
  for (const float x : v.voxels) ascii += std::to_string(static_cast<int>(x)) + " ";
  std::ofstream(dir / "ascii.nrrd", std::ios::binary) << header << "encoding: ascii\n\n" << ascii;
  const int bz = std::system(("bzip2 -kc " + testing::shell_quoted(dir / "big.raw") + " > " +
                              testing::shell_quoted(dir / "big.raw.bz2")).c_str());
  ASSERT_EQ(bz, 0);
  std::ofstream(dir / "bz.nhdr") << header << "encoding: bzip2\nendian: big\ndata file: big.raw.bz2\n";
  for (const char* name : {"big.nhdr", "hex.nrrd", "ascii.nrrd", "bz.nhdr"}) {
    EXPECT_EQ(read_scan(dir / name).voxels, v.voxels) << name;
    expect_slabs_read_as_a_whole(dir / name);
  }
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

void copy_prefix(const fs::path& from, const fs::path& to, uintmax_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string data(static_cast<size_t>(bytes), '\0');
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  std::ofstream(to, std::ios::binary) << data;
}

TEST(ScanSlabs, TruncatedOrCorruptFilesAreRefusedAsReadScanRefusesThem) {
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = values(slab_grid());
  for (const std::string name : {"s.nii.gz", "s.nii", "s.nrrd", "s.mha"}) {
    write_volume(v, dir / name);
    const uintmax_t size = fs::file_size(dir / name);
    const fs::path cut = dir / ("cut-" + name);
    copy_prefix(dir / name, cut, size - 7);
    const std::string want = message_of([&] { read_scan(cut); });
    ASSERT_NE(want, "(no error)") << name;
    const ImageInfo info = read_image_info(cut);
    for (const int64_t slab : {1, 7, 17})
      EXPECT_EQ(message_of([&] { read_scan_slabs(info, {}, {.slab_slices = slab}, [](int64_t, int64_t, const float*) {}); }),
                want)
          << name << " " << slab;
  }
  // A damaged byte in the middle of a gzip stream.
  write_volume(v, dir / "d.nrrd");
  std::string bytes = testing::read_text(dir / "d.nrrd");
  bytes[bytes.size() / 2 + 40] = static_cast<char>(bytes[bytes.size() / 2 + 40] ^ 0x5a);
  std::ofstream(dir / "d.nrrd", std::ios::binary) << bytes;
  const std::string want = message_of([&] { read_scan(dir / "d.nrrd"); });
  ASSERT_NE(want, "(no error)");
  const ImageInfo info = read_image_info(dir / "d.nrrd");
  EXPECT_EQ(message_of([&] { read_scan_slabs(info, {}, {.slab_slices = 1}, [](int64_t, int64_t, const float*) {}); }),
            want);
}

// Decoding on a second thread (ctx.threads != 1) hands out the same slabs in the same order,
// and a visitor that throws (a cancel) stops the decoder.
TEST(ScanSlabs, TheSameSlabsOnOneThreadOrTwo) {
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = values(slab_grid());
  write_volume(v, dir / "s.nii.gz");
  const ImageInfo info = read_image_info(dir / "s.nii.gz");
  for (const int threads : {1, 2}) {
    RunContext ctx;
    ctx.threads = threads;
    std::vector<float> got;
    read_scan_slabs(info, {}, {.slab_slices = 2}, [&](int64_t, int64_t n, const float* x) {
      got.insert(got.end(), x, x + n * 9 * 6);
    }, ctx);
    EXPECT_EQ(got, v.voxels) << threads;
    int seen = 0;
    EXPECT_THROW(read_scan_slabs(info, {}, {.slab_slices = 2}, [&](int64_t, int64_t, const float*) {
      if (++seen == 3) throw Cancelled();
    }, ctx), Cancelled) << threads;
    EXPECT_EQ(seen, 3);
  }
}

TEST(ScanSlabs, AScanOfFloatsIsNotReadAsLabels) {
  const fs::path dir = testing::scratch_dir();
  write_volume(values(slab_grid()), dir / "f.nrrd");
  const ImageInfo info = read_image_info(dir / "f.nrrd");
  EXPECT_EQ(message_of([&] { read_label_slabs(info, {}, {}, [](int64_t, int64_t, const int64_t*) {}); }),
            message_of([&] { read_labels(dir / "f.nrrd"); }));
}

}  // namespace
}  // namespace skelnav
