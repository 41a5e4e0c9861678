// --volume N: the volume a command reads of a 4-D INPUT (issue 29). A 4-D NRRD whose volume 1
// holds a block that volume 0 lacks: `region --threshold` finds the block only in volume 1;
// without --volume the first volume is read and a note says so; a volume the file lacks is
// refused (exit 2). `info` shows every dim.

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// 12 x 10 x 8 voxels x 2 volumes, uint8: volume 1 has a 4 x 4 x 4 block of 100 at (4..7)^3.
fs::path four_d_nrrd(const fs::path& dir) {
  const fs::path path = dir / "series.nrrd";
  std::ofstream out(path, std::ios::binary);
  out << "NRRD0004\ntype: uint8\ndimension: 4\nsizes: 12 10 8 2\nspace: left-posterior-superior\n"
         "space directions: (1,0,0) (0,1,0) (0,0,2) none\nkinds: domain domain domain time\n"
         "space origin: (0,0,0)\nencoding: raw\n\n";
  std::vector<uint8_t> v(12 * 10 * 8 * 2, 0);
  for (int k = 4; k < 8; ++k)
    for (int j = 4; j < 8; ++j)
      for (int i = 4; i < 8; ++i) v[static_cast<size_t>(12 * 10 * 8 + i + 12 * (j + 10 * k))] = 100;
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size()));
  return path;
}

TEST(VolumeOption, RegionReadsTheChosenVolumeOfA4dScan) {
  const fs::path dir = testing::scratch_dir();
  const fs::path scan = four_d_nrrd(dir);
  const std::string q = testing::shell_quoted(scan);
  auto r = testing::run_cli("region " + q + " --threshold 50:200 --seed 5,5,5 --volume 1 -o " +
                            testing::shell_quoted(dir / "block.nrrd"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "volume 1 of 2 (0 to 1)")) << r.output;
  EXPECT_TRUE(contains(r.output, "64 voxels")) << r.output;
  r = testing::run_cli("region " + q + " --threshold 50:200 --seed 5,5,5 -o " + testing::shell_quoted(dir / "none.nrrd"));
  EXPECT_EQ(r.exit_status, 2) << r.output;  // volume 0 has no block: the seed is outside the window
  EXPECT_TRUE(contains(r.output, "its first volume (0 of 2) is read; pass --volume N (0 to 1)")) << r.output;
  r = testing::run_cli("region " + q + " --threshold 50:200 --seed 5,5,5 --volume 2 -o " +
                       testing::shell_quoted(dir / "two.nrrd"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--volume 2: ")) << r.output;
  EXPECT_TRUE(contains(r.output, "holds 2 volumes (12 x 10 x 8 x 2): pass --volume 0 to 1")) << r.output;
  EXPECT_FALSE(fs::exists(dir / "two.nrrd"));
}

TEST(VolumeOption, InfoShowsEveryDimAndTheChosenVolumesRange) {
  const fs::path dir = testing::scratch_dir();
  const std::string q = testing::shell_quoted(four_d_nrrd(dir));
  auto r = testing::run_cli("info " + q);
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "dimension:   4")) << r.output;
  EXPECT_TRUE(contains(r.output, "dims:        12 x 10 x 8 x 2 (1920 voxels; volumes of 960)")) << r.output;
  EXPECT_TRUE(contains(r.output, "value range: 0 .. 0 (the volume read)")) << r.output;
  r = testing::run_cli("info " + q + " --volume 1");
  EXPECT_TRUE(contains(r.output, "value range: 0 .. 100 (the volume read)")) << r.output;
}

}  // namespace
}  // namespace skelnav
