// A NIfTI whose orientation is its sform alone (qform_code 0) with a sheared sform: ITK 5.2
// refuses it as "orthonormal", which says neither what is wrong nor what to do.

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

template <class T>
void poke(const fs::path& file, size_t at, T value) {
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  io.seekp(static_cast<std::streamoff>(at));
  io.write(reinterpret_cast<const char*>(&value), sizeof value);
}

// A 1 mm NIfTI-1 file whose orientation is only its sform, srow_x/y/z = `rows` (3x4, mm).
fs::path sform_only_nifti(const fs::path& dir, const std::string& name, const float (&rows)[3][4]) {
  Geometry g;
  g.dims = {6, 5, 4};
  ScalarVolume v(g, 1.0f);
  const fs::path path = dir / name;
  write_volume(v, path);
  poke<int16_t>(path, 252, 0);  // qform_code: none
  poke<int16_t>(path, 254, 1);  // sform_code: scanner
  for (size_t r = 0; r < 3; ++r)
    for (size_t c = 0; c < 4; ++c) poke<float>(path, 280 + 16 * r + 4 * c, rows[r][c]);
  return path;
}

TEST(Nifti, ShearedSformOnlyFileSaysWhatIsWrongAndWhatToDo) {
  const fs::path dir = testing::scratch_dir();
  // Index axis 1 leans 30 degrees towards axis 0 (column 1 = (0.5, 0.866, 0)): 60 degrees apart.
  const float sheared[3][4] = {{1, 0.5f, 0, -10}, {0, 0.8660254f, 0, 20}, {0, 0, 1, 30}};
  const fs::path path = sform_only_nifti(dir, "sheared.nii", sheared);
  try {
    read_scan(path);
    FAIL() << "a sheared sform was read";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("its sform (sform_code 1) has axes that are not perpendicular: index axes 0 and 1 meet at 60 "
                     "degrees, a sheared grid"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("resample"), std::string::npos) << m;
    EXPECT_NE(m.find("orthogonal qform"), std::string::npos) << m;
  }
  EXPECT_THROW(read_image_info(path), InputError);
  // The same file with a perpendicular sform reads, at the sform's place.
  const float rotated[3][4] = {{0, -1, 0, -10}, {1, 0, 0, 20}, {0, 0, 1, 30}};
  const ScalarVolume ok = read_scan(sform_only_nifti(dir, "rotated.nii", rotated));
  EXPECT_NEAR(ok.geometry.spacing_mm.x, 1.0, 1e-6);
  // The CLI: exit status 2, the message, no output.
  const auto r = testing::run_cli("region '" + path.string() + "' --auto-lumen -o '" + (dir / "out.nrrd").string() + "'");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("not perpendicular"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out.nrrd"));
}

}  // namespace
}  // namespace skelnav
