// Integer label images read as integers: through float32, labels above 2^24 merge
// (16777216 and 16777217 are the same float).

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// A 4x3x2 uint32 NRRD (raw, little-endian) holding `labels` in x-fastest order.
void write_uint32_nrrd(const fs::path& path, const std::vector<uint32_t>& labels) {
  std::string text = "NRRD0004\ntype: uint32\ndimension: 3\nsizes: 4 3 2\nencoding: raw\nendian: little\n"
                     "spacings: 1 1 1\n\n";
  const size_t at = text.size();
  text.resize(at + labels.size() * 4);
  std::memcpy(text.data() + at, labels.data(), labels.size() * 4);  // (x86: little-endian)
  std::ofstream(path, std::ios::binary) << text;
}

TEST(ImageIo, IntegerLabelsAboveTwoTo24ReadExactly) {
  const fs::path dir = testing::scratch_dir();
  std::vector<uint32_t> labels(24, 0);
  labels[1] = 16777216;
  labels[2] = 16777217;
  labels[23] = 4294967295u;
  write_uint32_nrrd(dir / "labels.nrrd", labels);
  const ImageInfo info = read_image_info(dir / "labels.nrrd");
  EXPECT_TRUE(stores_integers(info));
  const LabelVolume read = read_labels(dir / "labels.nrrd");
  ASSERT_EQ(read.voxels.size(), labels.size());
  for (size_t i = 0; i < labels.size(); ++i) EXPECT_EQ(read.voxels[i], static_cast<int64_t>(labels[i])) << i;
  // A float file is not read as labels.
  Geometry g;
  g.dims = {4, 3, 2};
  write_volume(ScalarVolume(g, 0.5f), dir / "float.nrrd");
  EXPECT_FALSE(stores_integers(read_image_info(dir / "float.nrrd")));
  EXPECT_THROW(read_labels(dir / "float.nrrd"), InputError);
}

}  // namespace
}  // namespace skelnav
