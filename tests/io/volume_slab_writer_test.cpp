// A volume written slab by slab in every format (volume_slab_writer.hpp), as int16 (a phantom's
// CT): read back equal to the volume write_volume writes, with the same NRRD header as ITK's.

#include "skelnav/io/volume_slab_writer.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/scan_slabs.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// A NRRD's header: up to its blank line.
std::string nrrd_header(const fs::path& p) {
  const std::string text = testing::read_text(p);
  return text.substr(0, text.find("\n\n") + 2);
}

TEST(VolumeSlabWriter, Int16InEveryFormatReadsBackAsWriteVolumesVolume) {
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {256, 128, 300};  // three slabs of default_slab_slices (128, 128, 44 slices)
  g.spacing_mm = {0.7, 0.8, 1.25};
  g.origin_mm = {-30, 12.5, -100};
  g.direction = {1, 0, 0, 0, -1, 0, 0, 0, 1};
  ASSERT_LT(default_slab_slices(g), g.dims[2]);
  Volume<int16_t> want;
  want.geometry = g;
  want.voxels.resize(static_cast<size_t>(g.voxel_count()));
  for (size_t v = 0; v < want.voxels.size(); ++v)
    want.voxels[v] = static_cast<int16_t>(static_cast<int64_t>(v * 7919 % 4001) - 1024);
  const int64_t slice = g.dims[0] * g.dims[1];
  int64_t next_k = 0;
  const SlabFiller fill = [&](int64_t k0, int64_t slices, unsigned char* out) {
    EXPECT_EQ(k0, next_k);  // in order
    next_k = k0 + slices;
    std::memcpy(out, want.voxels.data() + k0 * slice, static_cast<size_t>(slices * slice) * sizeof(int16_t));
  };
  for (const std::string ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"}) {
    SCOPED_TRACE(ext);
    next_k = 0;
    const fs::path p = dir / ("slabs" + ext), itk = dir / ("itk" + ext);
    ASSERT_TRUE(write_volume_slabs(p, g, StoredType::kInt16, fill));
    EXPECT_EQ(next_k, g.dims[2]);
    write_volume(want, itk);
    EXPECT_EQ(read_image_info(p).component_type, "int16");
    const ScalarVolume back = read_scan(p), itk_back = read_scan(itk);
    EXPECT_TRUE(same_grid(back.geometry, itk_back.geometry, 1e-6));
    EXPECT_EQ(back.voxels, itk_back.voxels);
    if (ext == ".nrrd") {
      EXPECT_EQ(nrrd_header(p), nrrd_header(itk));
    }
  }
}

TEST(VolumeSlabWriter, AFillerThatFailsWhileABatchIsDeflatedLeavesNoFile) {
  // A batch is deflated on threads of its own while the next is filled: a filler's error then
  // must still reach the caller (the deflating threads joined, not left running) and leave no
  // file, in every compressed format.
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {256, 128, 700};  // 128 slices a slab: several batches whatever the cores
  int64_t calls = 0;
  const SlabFiller fill = [&](int64_t k0, int64_t slices, unsigned char* out) {
    if (++calls == 2) throw InputError("the filler failed");
    for (int64_t v = 0; v < slices * g.dims[0] * g.dims[1]; ++v)
      reinterpret_cast<int16_t*>(out)[v] = static_cast<int16_t>((k0 * 131 + v * 7919) % 4001);
  };
  for (const std::string ext : {".nrrd", ".nii.gz", ".mha"}) {
    SCOPED_TRACE(ext);
    calls = 0;
    const fs::path p = dir / ("failed" + ext);
    EXPECT_THROW(write_volume_slabs(p, g, StoredType::kInt16, fill), InputError);
    EXPECT_EQ(calls, 2);
    EXPECT_FALSE(fs::exists(p));
  }
}

}  // namespace
}  // namespace skelnav
