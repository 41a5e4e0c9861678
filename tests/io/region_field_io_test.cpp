// Fields and masks of regions written on the scan's grid: a .nrrd slab by slab gives the voxels
// and the header write_volume gives (ITK's), over several slabs, constant ones included; a
// NIfTI, MetaImage or .nhdr the voxels and ITK's geometry.

#include "skelnav/io/region_field_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "skelnav/io/scan_slabs.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

Geometry tall_grid() {
  // 128 x 128 x 600: three slabs (256, 256 and 88 slices), the last two beyond the region.
  Geometry g;
  g.dims = {128, 128, 600};
  g.spacing_mm = {0.7, 0.7, 1.25};
  g.origin_mm = {-40.5, 12.25, -300};
  const double a = 0.3;
  g.direction = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  return g;
}

// A slanted tube through the first slab and across its face into the second.
Region tube(const Geometry& g, int64_t k_end) {
  MaskVolume m(g, 0);
  for (int64_t k = 3; k < k_end; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i)
        if (std::hypot(i - 40.0 - 0.1 * k, j - 60.0) < 9) m.at(i, j, k) = 1;
  return Region::from_mask(m);
}

std::string header_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  return text.substr(0, text.find("\n\n") + 2);
}

TEST(RegionFieldIo, ANrrdWrittenInSlabsHoldsTheFieldAndItksHeader) {
  const fs::path dir = testing::scratch_dir();
  const Geometry g = tall_grid();
  ASSERT_EQ(default_slab_slices(g), 256);
  const Region r = tube(g, 300);
  std::vector<float> values(static_cast<size_t>(r.size()));
  for (size_t v = 0; v < values.size(); ++v) values[v] = 0.5f + static_cast<float>(v % 97);
  ScalarVolume want(g, -1.0f);
  for (int64_t v = 0; v < r.size(); ++v) want.at(r.scan_ijk_of(v)) = values[static_cast<size_t>(v)];
  write_volume(want, dir / "itk.nrrd");
  for (const bool compress : {true, false}) {
    SCOPED_TRACE(compress ? "gzip" : "raw");
    const fs::path p = dir / (compress ? "field.nrrd" : "field-raw.nrrd");
    write_region_field(r, values, -1.0f, p, {.compress = compress});
    const ScalarVolume back = read_scan(p);
    EXPECT_TRUE(same_grid(back.geometry, g, 1e-9));
    EXPECT_EQ(back.voxels, want.voxels);
    std::string itk = header_of(dir / "itk.nrrd");
    if (!compress) itk.replace(itk.find("encoding: gzip"), 14, "encoding: raw");
    EXPECT_EQ(header_of(p), itk);
  }
}

// NIfTI, MetaImage and detached NRRD slab by slab (nifti_slab_writer.hpp,
// metaimage_slab_writer.hpp, nrrd_slab_writer.hpp): the voxels and the geometry ITK's writer
// gives, on a rotated grid, a left-handed (flipped) one and an oblique one; .nii, .nii.gz, .mha
// compressed and raw, .mhd, .nhdr.
TEST(RegionFieldIo, NiftiAndMetaImageWrittenInSlabsHoldTheFieldAndItsGeometry) {
  const fs::path dir = testing::scratch_dir();
  std::vector<Geometry> grids{tall_grid(), tall_grid(), tall_grid()};
  grids[1].direction = {1, 0, 0, 0, -1, 0, 0, 0, 1};  // j flipped: det -1
  const double a = 0.4, b = 0.25;                      // oblique: about z, then about x
  grids[2].direction = {std::cos(a), -std::sin(a) * std::cos(b), std::sin(a) * std::sin(b),
                        std::sin(a), std::cos(a) * std::cos(b), -std::cos(a) * std::sin(b),
                        0, std::sin(b), std::cos(b)};
  for (size_t n = 0; n < grids.size(); ++n) {
    const Geometry& g = grids[n];
    const Region r = tube(g, 300);
    std::vector<float> values(static_cast<size_t>(r.size()));
    for (size_t v = 0; v < values.size(); ++v) values[v] = 0.25f + static_cast<float>(v % 89);
    ScalarVolume want(g, 0.0f);
    for (int64_t v = 0; v < r.size(); ++v) want.at(r.scan_ijk_of(v)) = values[static_cast<size_t>(v)];
    // (.nii is raw and .nii.gz compressed whatever the option; .mha follows it.)
    for (const auto& [ext, compress] : {std::pair<std::string, bool>{".nii", true}, {".nii.gz", true}, {".mha", true},
                                        {".mha", false}, {".mhd", true}, {".nhdr", true}}) {
      SCOPED_TRACE("grid " + std::to_string(n) + ", " + ext + (compress ? "" : " raw"));
      write_volume(want, dir / ("itk" + ext), {.compress = compress});
      const Geometry itk = read_scan_geometry(dir / ("itk" + ext)).geometry;
      const fs::path p = dir / ("field" + ext);
      write_region_field(r, values, 0.0f, p, {.compress = compress});
      const ScalarVolume back = read_scan(p);
      EXPECT_EQ(back.voxels, want.voxels);
      EXPECT_TRUE(same_grid(back.geometry, itk, 1e-5));
      EXPECT_TRUE(same_grid(back.geometry, g, 1e-4));
      if (ext == ".nii") continue;
      // A mask, too (uint8), and the same bytes every time.
      write_region_labels({&r}, {3}, dir / ("m1" + ext), {.compress = compress});
      write_region_labels({&r}, {3}, dir / ("m2" + ext), {.compress = compress});
      const std::string data = ext == ".mhd" ? ".zraw" : ext == ".nhdr" ? ".raw.gz" : "";  // (a detached header's)
      EXPECT_EQ(testing::read_text(dir / ("m1" + (data.empty() ? ext : data))),
                testing::read_text(dir / ("m2" + (data.empty() ? ext : data))));
      const LabelVolume labels = read_labels(dir / ("m1" + ext));
      int64_t threes = 0;
      for (const int64_t x : labels.voxels) threes += x == 3;
      EXPECT_EQ(threes, r.size());
    }
  }
}

TEST(RegionFieldIo, RegionLabelsInSlabs) {
  const fs::path dir = testing::scratch_dir();
  const Geometry g = tall_grid();
  const Region a = tube(g, 300);
  MaskVolume m(g, 0);
  for (int64_t k = 520; k < 540; ++k) m.at(100, 100, k) = 1;  // in the last slab
  const Region b = Region::from_mask(m);
  for (const std::string name : {"labels.nrrd", "labels.mha"}) {
    write_region_labels({&a, &b}, {1, 7}, dir / name);
    const ScalarVolume back = read_scan(dir / name);
    int64_t ones = 0, sevens = 0, others = 0;
    for (const float x : back.voxels) {
      ones += x == 1;
      sevens += x == 7;
      others += x != 0 && x != 1 && x != 7;
    }
    EXPECT_EQ(ones, a.size()) << name;
    EXPECT_EQ(sevens, 20) << name;
    EXPECT_EQ(others, 0) << name;
    EXPECT_EQ(back.at({100, 100, 530}), 7.0f) << name;
  }
  // The same bytes as ITK's mask, once decompressed: the header matches too.
  MaskVolume itk(g, 0);
  for (int64_t v = 0; v < a.size(); ++v) itk.at(a.scan_ijk_of(v)) = 1;
  for (int64_t v = 0; v < b.size(); ++v) itk.at(b.scan_ijk_of(v)) = 7;
  write_volume(itk, dir / "itk.nrrd");
  EXPECT_EQ(header_of(dir / "labels.nrrd"), header_of(dir / "itk.nrrd"));
  EXPECT_EQ(read_scan(dir / "labels.nrrd").voxels, read_scan(dir / "itk.nrrd").voxels);
}

TEST(RegionFieldIo, WritingIsDeterministic) {
  const fs::path dir = testing::scratch_dir();
  const Geometry g = tall_grid();
  const Region r = tube(g, 200);
  const std::vector<float> values(static_cast<size_t>(r.size()), 2.5f);
  write_region_field(r, values, 0.0f, dir / "a.nrrd");
  write_region_field(r, values, 0.0f, dir / "b.nrrd");
  EXPECT_EQ(testing::read_text(dir / "a.nrrd"), testing::read_text(dir / "b.nrrd"));
}

}  // namespace
}  // namespace skelnav
