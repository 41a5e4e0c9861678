// `skelnav info`: what it prints for generated files and the real DICOM series, and
// its errors (exit status 2 with a message).

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(InfoCommand, PrintsGeometryPixelTypeAndValueRange) {
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {6, 5, 4};
  g.spacing_mm = {0.5, 0.75, 2.5};
  g.origin_mm = {-20, 10.5, 300};
  g.direction = {0, 1, 0, -1, 0, 0, 0, 0, 1};
  ScalarVolume v(g, 0.0f);
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = -1000.0f + static_cast<float>(i);
  write_volume(v, dir / "scan.nrrd");
  const auto r = testing::run_cli("info " + quoted(dir / "scan.nrrd"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "format:      NRRD")) << r.output;
  EXPECT_TRUE(contains(r.output, "dims:        6 x 5 x 4 (120 voxels)")) << r.output;
  EXPECT_TRUE(contains(r.output, "spacing_mm:  0.5 0.75 2.5")) << r.output;
  EXPECT_TRUE(contains(r.output, "origin_mm:   -20 10.5 300")) << r.output;
  EXPECT_TRUE(contains(r.output, "direction:   [0 1 0; -1 0 0; 0 0 1]")) << r.output;
  EXPECT_TRUE(contains(r.output, "pixel type:  float32, scalar")) << r.output;
  EXPECT_TRUE(contains(r.output, "value range: -1000 .. -881")) << r.output;

  const auto h = testing::run_cli("info --header-only " + quoted(dir / "scan.nrrd"));
  EXPECT_EQ(h.exit_status, 0);
  EXPECT_FALSE(contains(h.output, "value range")) << h.output;
}

TEST(InfoCommand, DescribesA2dImageWithoutReadingIt) {
  const fs::path dir = testing::scratch_dir();
  std::ofstream f(dir / "slice.mha", std::ios::binary);
  f << "ObjectType = Image\nNDims = 2\nDimSize = 4 3\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n"
    << std::string(12, '\1');
  f.close();
  const auto r = testing::run_cli("info " + quoted(dir / "slice.mha"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "dimension:   2")) << r.output;
  EXPECT_TRUE(contains(r.output, "not computed")) << r.output;
}

TEST(InfoCommand, MissingOrUnsupportedInputExitsWith2) {
  const fs::path dir = testing::scratch_dir();
  auto r = testing::run_cli("info " + quoted(dir / "absent.nii.gz"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "does not exist")) << r.output;
  std::ofstream(dir / "notes.txt") << "text";
  r = testing::run_cli("info " + quoted(dir / "notes.txt"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "unsupported")) << r.output;
  fs::create_directories(dir / "empty");
  r = testing::run_cli("info " + quoted(dir / "empty"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "no DICOM series")) << r.output;
  r = testing::run_cli("info");
  EXPECT_EQ(r.exit_status, 2) << r.output;
}

TEST(InfoCommand, ListsTheSeriesOfTheChestCtFolder) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const auto r = testing::run_cli("info --header-only " + quoted(testing::shared_data("lidc-idri-0314-chest-ct/dicom")));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "format:      DICOM series")) << r.output;
  EXPECT_TRUE(contains(r.output, "dims:        512 x 512 x 275")) << r.output;
  EXPECT_TRUE(contains(r.output, "spacing_mm:  0.78125 0.78125 1")) << r.output;
  EXPECT_TRUE(contains(r.output, "pixel type:  int16, scalar")) << r.output;
  EXPECT_TRUE(contains(r.output, "series:      1 found")) << r.output;
  EXPECT_TRUE(contains(r.output, "* 1.3.6.1.4.1.14519.5.2.1.6279.6001.154677396354641150280013275227  275 slices  CT"))
      << r.output;
  const auto bad = testing::run_cli("info --header-only --series 9.9.9 " +
                                    quoted(testing::shared_data("lidc-idri-0314-chest-ct/dicom")));
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_TRUE(contains(bad.output, "DICOM series 9.9.9 is not in")) << bad.output;
}

}  // namespace
}  // namespace skelnav
