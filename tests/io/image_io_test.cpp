// Image I/O: round trips in every format (geometry incl. oblique direction and
// anisotropic spacing, values), header-only info, every read/write error, and the
// real chest CT DICOM series.

#include "skelnav/io/dicom_length_check.hpp"
#include "skelnav/io/image_io.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_info.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// An oblique, anisotropic grid: rotation of 30 deg about z then 20 deg about x.
Geometry oblique_geometry() {
  Geometry g;
  g.dims = {7, 5, 4};
  g.spacing_mm = {0.7, 1.3, 2.5};
  g.origin_mm = {-12.5, 30.25, 101.0};
  const double a = 30.0 * M_PI / 180.0, b = 20.0 * M_PI / 180.0;
  const double rz[9] = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  const double rx[9] = {1, 0, 0, 0, std::cos(b), -std::sin(b), 0, std::sin(b), std::cos(b)};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += rx[3 * r + k] * rz[3 * k + c];
      g.direction[static_cast<size_t>(3 * r + c)] = s;
    }
  return g;
}

ScalarVolume ramp(const Geometry& g) {
  ScalarVolume v(g);
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = -1000.0f + 3.25f * static_cast<float>(i);
  return v;
}

void expect_same_geometry(const Geometry& a, const Geometry& b, double tol) {
  EXPECT_EQ(a.dims, b.dims);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a.spacing_mm[i], b.spacing_mm[i], tol) << "spacing " << i;
    EXPECT_NEAR(a.origin_mm[i], b.origin_mm[i], tol * 10) << "origin " << i;
  }
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(a.direction[i], b.direction[i], tol) << "direction " << i;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

// A MetaImage with an inline float payload: a hand-made file of any shape.
void write_meta(const fs::path& p, const std::string& header_lines, size_t floats) {
  std::string text = "ObjectType = Image\n" + header_lines + "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n";
  text.append(floats * sizeof(float), '\0');
  write_text(p, text);
}

bool only_file_in(const fs::path& dir, const std::string& name) {
  int n = 0;
  bool found = false;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++n;
    found |= e.path().filename() == name;
  }
  return n == 1 && found;
}

class RoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RoundTrip, FloatVolumeKeepsGeometryAndValues) {
  const fs::path dir = testing::scratch_dir();
  const fs::path path = dir / ("field" + GetParam());
  const ScalarVolume original = ramp(oblique_geometry());
  write_volume(original, path);
  ASSERT_TRUE(fs::exists(path));
  const ScalarVolume back = read_scan(path);
  // NIfTI stores geometry in float32: a looser tolerance.
  const double tol = GetParam().find(".nii") != std::string::npos ? 2e-5 : 1e-9;
  expect_same_geometry(back.geometry, original.geometry, tol);
  ASSERT_EQ(back.voxels.size(), original.voxels.size());
  for (size_t i = 0; i < back.voxels.size(); ++i) ASSERT_EQ(back.voxels[i], original.voxels[i]) << i;

  const ImageInfo info = read_image_info(path);
  EXPECT_EQ(info.component_type, "float32");
  EXPECT_EQ(info.components, 1);
  EXPECT_EQ(info.dimension, 3);
  expect_same_geometry(info.geometry, original.geometry, tol);
}

// Every format keeps a NaN or infinite voxel as not finite (ITK 5.2's NIfTI reader alone made
// them 0, which would pass for a real value: image_io sets them back from the file).
TEST_P(RoundTrip, NonFiniteVoxelsStayNonFinite) {
  const fs::path dir = testing::scratch_dir();
  ScalarVolume v = ramp(oblique_geometry());
  v.voxels[3] = std::numeric_limits<float>::quiet_NaN();
  v.voxels[40] = std::numeric_limits<float>::infinity();
  v.voxels[v.voxels.size() - 1] = -std::numeric_limits<float>::infinity();
  const fs::path file = dir / ("nan" + GetParam());
  write_volume(v, file);
  const ScalarVolume back = read_scan(file);
  ASSERT_EQ(back.voxels.size(), v.voxels.size());
  for (size_t i = 0; i < v.voxels.size(); ++i) {
    if (std::isfinite(v.voxels[i])) {
      EXPECT_FLOAT_EQ(back.voxels[i], v.voxels[i]) << i;
    } else {
      EXPECT_FALSE(std::isfinite(back.voxels[i])) << i << " read as " << back.voxels[i];
    }
  }
}

TEST_P(RoundTrip, MaskKeepsGeometryAndValuesAsUint8) {
  const fs::path dir = testing::scratch_dir();
  const fs::path path = dir / ("mask" + GetParam());
  Geometry g = oblique_geometry();
  g.dims = {6, 9, 3};
  MaskVolume mask(g, 0);
  for (size_t i = 0; i < mask.voxels.size(); ++i) mask.voxels[i] = static_cast<uint8_t>((i * 7) % 5 == 0 ? i % 256 : 0);
  write_volume(mask, path);
  const ImageInfo info = read_image_info(path);
  EXPECT_EQ(info.component_type, "uint8");
  const ScalarVolume back = read_scan(path);
  const double tol = GetParam().find(".nii") != std::string::npos ? 2e-5 : 1e-9;
  expect_same_geometry(back.geometry, g, tol);
  for (size_t i = 0; i < mask.voxels.size(); ++i) ASSERT_EQ(back.voxels[i], static_cast<float>(mask.voxels[i]));
}

TEST_P(RoundTrip, WritingIsDeterministicAndLeavesNoTemporaryFiles) {
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = ramp(oblique_geometry());
  const fs::path a = dir / "a" / ("f" + GetParam());
  const fs::path b = dir / "b" / ("f" + GetParam());
  fs::create_directories(a.parent_path());
  fs::create_directories(b.parent_path());
  write_volume(v, a);
  write_volume(v, b);
  auto bytes = [](const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  EXPECT_EQ(bytes(a), bytes(b));
  // Only the target (and for detached headers its data file) remains.
  for (const auto& e : fs::directory_iterator(a.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
    EXPECT_EQ(e.path().filename().string().find("staging"), std::string::npos) << e.path();
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip, ::testing::Values(".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"),
                         [](const auto& info) {
                           std::string s = info.param.substr(1);
                           for (char& c : s)
                             if (c == '.') c = '_';
                           return s;
                         });

TEST(ImageIo, DetachedHeaderNamesItsFinalDataFile) {
  const fs::path dir = testing::scratch_dir();
  write_volume(ramp(oblique_geometry()), dir / "f.mhd", {.compress = false});
  EXPECT_TRUE(fs::exists(dir / "f.raw"));
  // The folder can be moved: the header refers to its data file by its final name.
  fs::rename(dir, dir.string() + "-moved");
  const ScalarVolume back = read_scan(dir.string() + "-moved/f.mhd");
  EXPECT_EQ(back.voxels, ramp(oblique_geometry()).voxels);
  fs::remove_all(dir.string() + "-moved");
}

TEST(ImageIo, MissingFileIsAnInputError) {
  const fs::path dir = testing::scratch_dir();
  try {
    read_scan(dir / "nope.nii.gz");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_image_info(dir / "nope.nrrd"), InputError);
}

TEST(ImageIo, UnsupportedFormatIsAnInputError) {
  const fs::path dir = testing::scratch_dir();
  write_text(dir / "notes.txt", "hello, not an image\n");
  try {
    read_scan(dir / "notes.txt");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unsupported"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, CorruptFileIsAnInputError) {
  const fs::path dir = testing::scratch_dir();
  write_text(dir / "broken.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 10 10\n");
  EXPECT_THROW(read_scan(dir / "broken.nrrd"), InputError);
  write_text(dir / "broken.nii.gz", "garbage garbage garbage");
  EXPECT_THROW(read_scan(dir / "broken.nii.gz"), InputError);
  // A truncated payload: header promises 1000 floats, file holds 10.
  write_meta(dir / "short.mha", "NDims = 3\nDimSize = 10 10 10\n", 10);
  EXPECT_THROW(read_scan(dir / "short.mha"), InputError);
  std::string nrrd = "NRRD0004\ntype: float\ndimension: 3\nsizes: 10 10 10\nencoding: raw\nendian: little\n\n";
  nrrd.append(40, '\0');
  write_text(dir / "short.nrrd", nrrd);
  EXPECT_THROW(read_scan(dir / "short.nrrd"), InputError);
}

// The first `bytes` of a file, as a cut download or copy leaves it.
void copy_prefix(const fs::path& from, const fs::path& to, uintmax_t bytes) {
  std::ifstream in(from, std::ios::binary);
  std::string data(static_cast<size_t>(bytes), '\0');
  in.read(data.data(), static_cast<std::streamsize>(bytes));
  write_text(to, data);
}

TEST(ImageIo, TruncatedNiftiIsAnInputError) {
  // ITK's NIfTI reader fills what it could read and returns; the check must refuse the file.
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {40, 30, 20};
  ScalarVolume v(g);
  uint32_t state = 12345;  // values that do not compress to nothing
  for (float& x : v.voxels) {
    state = state * 1664525u + 1013904223u;
    x = static_cast<float>(state >> 20) - 1024.0f;
  }
  for (const char* name : {"scan.nii", "scan.nii.gz"}) {
    SCOPED_TRACE(name);
    const fs::path whole = dir / name;
    write_volume(v, whole);
    EXPECT_EQ(read_scan(whole).voxels, v.voxels);
    const uintmax_t size = fs::file_size(whole);
    for (const uintmax_t keep : {size / 2, size - 1}) {
      const fs::path cut = dir / ("cut-" + std::to_string(keep) + "-" + name);
      copy_prefix(whole, cut, keep);
      try {
        read_scan(cut);
        FAIL() << "a file cut to " << keep << " of " << size << " bytes was read";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
      }
    }
  }
}

// Patches `count` little-endian floats at byte `at` of a file by f(value).
template <class F>
void patch_floats(const fs::path& file, size_t at, int count, F f) {
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  for (int i = 0; i < count; ++i) {
    float value = 0;
    io.seekg(static_cast<std::streamoff>(at + 4 * static_cast<size_t>(i)));
    io.read(reinterpret_cast<char*>(&value), 4);
    value = f(value);
    io.seekp(static_cast<std::streamoff>(at + 4 * static_cast<size_t>(i)));
    io.write(reinterpret_cast<const char*>(&value), 4);
  }
}

TEST(ImageIo, NiftiUnitsAndAZeroSlopeReadAsTheStandardSays) {
  // ITK 5.2 converts a micron file's spacing to mm but not its origin, and adds scl_inter when
  // scl_slope is 0 (NIfTI-1: no scaling). The reader sets both right.
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {6, 5, 4};
  g.spacing_mm = {2, 2, 3};
  g.origin_mm = {-10, 20, 30};
  ScalarVolume v(g);
  for (size_t i = 0; i < v.voxels.size(); ++i) v.voxels[i] = static_cast<float>(i) - 50.0f;
  const fs::path mm = dir / "mm.nii";
  write_volume(v, mm);
  // The same volume in microns: every length of the header x 1000, xyzt_units = 3.
  const fs::path um = dir / "um.nii";
  fs::copy_file(mm, um);
  auto times_1000 = [](float x) { return 1000 * x; };
  patch_floats(um, 80, 3, times_1000);   // pixdim[1..3]
  patch_floats(um, 268, 3, times_1000);  // qoffset_x, y, z
  patch_floats(um, 280, 12, times_1000); // srow_x, srow_y, srow_z
  {
    std::fstream io(um, std::ios::in | std::ios::out | std::ios::binary);
    io.seekg(123);
    char units = 0;
    io.read(&units, 1);
    units = static_cast<char>((units & ~7) | 3);
    io.seekp(123);
    io.write(&units, 1);
  }
  const ScalarVolume back = read_scan(um);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(back.geometry.spacing_mm[a], g.spacing_mm[a], 1e-4) << a;
    EXPECT_NEAR(back.geometry.origin_mm[a], g.origin_mm[a], 1e-3) << a;
  }
  // scl_slope 0 with scl_inter -1024: the values as stored.
  const fs::path zero = dir / "slope0.nii";
  fs::copy_file(mm, zero);
  patch_floats(zero, 112, 1, [](float) { return 0.0f; });
  patch_floats(zero, 116, 1, [](float) { return -1024.0f; });
  EXPECT_EQ(read_scan(zero).voxels, v.voxels);
  // A pixdim of 0 (ITK would read 1 mm) is refused. (The file's sform would give the
  // spacing: dropped here, as in a file written by a tool that fills only pixdim.)
  const fs::path no_spacing = dir / "pixdim0.nii";
  fs::copy_file(mm, no_spacing);
  patch_floats(no_spacing, 88, 1, [](float) { return 0.0f; });  // pixdim[3]
  {
    std::fstream io(no_spacing, std::ios::in | std::ios::out | std::ios::binary);
    const char none[2] = {0, 0};
    io.seekp(252);  // qform_code, sform_code: no orientation beyond pixdim
    io.write(none, 2);
    io.seekp(254);
    io.write(none, 2);
  }
  EXPECT_THROW(read_scan(no_spacing), InputError);
}

TEST(ImageIo, NrrdInLeftAnteriorSuperiorSpaceIsRefused) {
  // ITK 5.2 reads it mirrored in x and y; refused rather than read at the wrong place.
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {6, 5, 4};
  ScalarVolume v(g);
  write_volume(v, dir / "lps.nrrd");
  std::ifstream in(dir / "lps.nrrd", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "space: left-posterior-superior";
  ASSERT_NE(text.find(from), std::string::npos) << text.substr(0, 300);
  text.replace(text.find(from), from.size(), "space: left-anterior-superior");
  std::ofstream(dir / "las.nrrd", std::ios::binary) << text;
  EXPECT_NO_THROW(read_scan(dir / "lps.nrrd"));
  try {
    read_scan(dir / "las.nrrd");
    FAIL() << "a left-anterior-superior NRRD was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reads mirrored"), std::string::npos) << e.what();
  }
  // Lengths in metres would be read as mm (1000x too small).
  const std::string lps = "space: left-posterior-superior\n";
  std::string metres((std::istreambuf_iterator<char>(std::ifstream(dir / "lps.nrrd", std::ios::binary).rdbuf())),
                     std::istreambuf_iterator<char>());
  metres.insert(metres.find(lps) + lps.size(), "space units: \"m\" \"m\" \"m\"\n");
  std::ofstream(dir / "metres.nrrd", std::ios::binary) << metres;
  EXPECT_THROW(read_scan(dir / "metres.nrrd"), InputError);
  std::string millimetres = metres;
  millimetres.replace(millimetres.find("\"m\" \"m\" \"m\""), 11, "\"mm\" \"mm\" \"mm\"");
  std::ofstream(dir / "millimetres.nrrd", std::ios::binary) << millimetres;
  EXPECT_NO_THROW(read_scan(dir / "millimetres.nrrd"));
}

TEST(ImageIo, TwoDimensionalImageIsRejected) {
  const fs::path dir = testing::scratch_dir();
  write_meta(dir / "slice.mha", "NDims = 2\nDimSize = 8 6\n", 48);
  const ImageInfo info = read_image_info(dir / "slice.mha");  // info describes it
  EXPECT_EQ(info.dimension, 2);
  try {
    read_scan(dir / "slice.mha");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2-D"), std::string::npos) << e.what();
  }
  // A 3-D file with a single slice is a 2-D image too.
  write_meta(dir / "one.mha", "NDims = 3\nDimSize = 8 6 1\n", 48);
  EXPECT_THROW(read_scan(dir / "one.mha"), InputError);
}

TEST(ImageIo, VectorImageIsRejected) {
  const fs::path dir = testing::scratch_dir();
  write_meta(dir / "rgb.mha", "NDims = 3\nDimSize = 4 4 4\nElementNumberOfChannels = 3\n", 3 * 64);
  const ImageInfo info = read_image_info(dir / "rgb.mha");
  EXPECT_EQ(info.components, 3);
  try {
    read_scan(dir / "rgb.mha");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vector"), std::string::npos) << e.what();
  }
}

TEST(ImageIo, FolderWithoutDicomSeriesIsAnInputError) {
  const fs::path dir = testing::scratch_dir();
  fs::create_directories(dir / "empty");
  fs::create_directories(dir / "text");
  write_text(dir / "text" / "readme.txt", "no dicom here");
  for (const char* sub : {"empty", "text"}) {
    try {
      read_scan(dir / sub);
      FAIL() << "no error for " << sub;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("no DICOM series"), std::string::npos) << e.what();
    }
  }
}

TEST(ImageIo, WriteErrorsLeaveNothingBehind) {
  const fs::path dir = testing::scratch_dir();
  const ScalarVolume v = ramp(oblique_geometry());
  EXPECT_THROW(write_volume(v, dir / "field.png"), InputError);
  EXPECT_THROW(write_volume(v, dir / "field"), InputError);
  EXPECT_THROW(check_writable_volume_path(dir / "field.vtk"), InputError);
  EXPECT_NO_THROW(check_writable_volume_path(dir / "field.nii.gz"));
  EXPECT_THROW(write_volume(v, dir / "missing-folder" / "field.nrrd"), std::exception);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(ImageIo, ReadingDoesNotTouchTheFile) {
  const fs::path dir = testing::scratch_dir();
  write_volume(ramp(oblique_geometry()), dir / "f.nrrd");
  const auto before = fs::last_write_time(dir / "f.nrrd");
  read_scan(dir / "f.nrrd");
  EXPECT_EQ(fs::last_write_time(dir / "f.nrrd"), before);
  EXPECT_TRUE(only_file_in(dir, "f.nrrd"));
}

// ------------------------------------------------------------ real data

constexpr const char* kChest = "lidc-idri-0314-chest-ct/dicom";

TEST(ChestCtDicom, HeaderListsOneSeriesWithTheTrueGeometry) {
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const ImageInfo info = read_image_info(testing::shared_data(kChest));
  EXPECT_EQ(info.format, "DICOM series");
  ASSERT_EQ(info.series.size(), 1u);
  EXPECT_EQ(info.series[0].slices, 275);
  EXPECT_EQ(info.series[0].uid, "1.3.6.1.4.1.14519.5.2.1.6279.6001.154677396354641150280013275227");
  EXPECT_EQ(info.series[0].modality, "CT");
  EXPECT_EQ(info.selected_uid, info.series[0].gdcm_id);
  EXPECT_EQ(info.component_type, "int16");
  EXPECT_EQ(info.geometry.dims, (Index3{512, 512, 275}));
  EXPECT_NEAR(info.geometry.spacing_mm.x, 0.78125, 1e-6);
  EXPECT_NEAR(info.geometry.spacing_mm.y, 0.78125, 1e-6);
  EXPECT_NEAR(info.geometry.spacing_mm.z, 1.0, 1e-4);
  // Axial slices, sorted toward the head (+z in LPS).
  EXPECT_NEAR(info.geometry.direction[8], 1.0, 1e-6);

  // --series by SeriesInstanceUID selects it; an unknown UID is an InputError naming the known one.
  EXPECT_NO_THROW(read_image_info(testing::shared_data(kChest), {.series_uid = info.series[0].uid}));
  try {
    read_image_info(testing::shared_data(kChest), {.series_uid = "1.2.3"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(info.series[0].uid), std::string::npos) << e.what();
  }
}

// The files of the chest CT's ten lowest slices, from the lowest up (the file numbers do not
// follow the slice positions; a series must step evenly, so a subset has to be consecutive).
const int kLowestTen[10] = {197, 160, 152, 7, 23, 35, 30, 44, 263, 82};

std::string dicom_name(int number) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.dcm", number);
  return name;
}

TEST(ChestCtDicom, SeriesWithACutFileIsAnInputError) {
  // GDCM reads a cut file with a warning only; the series must be refused, naming the file.
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const fs::path dir = testing::scratch_dir();
  for (int n = 0; n < 4; ++n)
    fs::create_symlink(testing::shared_data(kChest) / dicom_name(kLowestTen[n]), dir / dicom_name(kLowestTen[n]));
  EXPECT_EQ(read_scan(dir).geometry.dims, (Index3{512, 512, 4}));
  // Cut inside its pixel data, and by its last 2 bytes (where only the exact end of the Pixel
  // Data element, found in the header, tells).
  const std::string cut = dicom_name(kLowestTen[2]);
  const fs::path whole = testing::shared_data(kChest) / cut;
  for (const uintmax_t keep : {uintmax_t{300000}, fs::file_size(whole) - 2}) {
    fs::remove(dir / cut);
    copy_prefix(whole, dir / cut, keep);
    try {
      read_scan(dir);
      FAIL() << "a series with a file cut to " << keep << " bytes was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
  }
}

TEST(ChestCtDicom, SeriesWithASliceTwiceOrMissingSlicesIsAnInputError) {
  // The volume stacks the files at one spacing: a copied file (GDCM then cannot sort and keeps
  // the names' order) or a gap would give invented mm coordinates.
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const fs::path dir = testing::scratch_dir();
  for (int n = 0; n < 6; ++n)
    fs::create_symlink(testing::shared_data(kChest) / dicom_name(kLowestTen[n]), dir / dicom_name(kLowestTen[n]));
  EXPECT_EQ(read_scan(dir).geometry.dims, (Index3{512, 512, 6}));
  fs::create_symlink(testing::shared_data(kChest) / dicom_name(kLowestTen[2]), dir / "zz_copy.dcm");
  auto message = [&] {
    try {
      read_scan(dir);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  // The header alone (what `info --header-only` reads) refuses too, before GDCM's false spacing
  // can be shown.
  auto header_message = [&] {
    try {
      read_image_info(dir);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("read");
  };
  EXPECT_NE(message().find("holds a slice twice"), std::string::npos) << message();
  EXPECT_NE(header_message().find("holds a slice twice"), std::string::npos) << header_message();
  fs::remove(dir / "zz_copy.dcm");
  fs::remove(dir / dicom_name(kLowestTen[2]));
  fs::remove(dir / dicom_name(kLowestTen[3]));
  EXPECT_NE(message().find("not evenly spaced"), std::string::npos) << message();
  EXPECT_NE(header_message().find("not evenly spaced"), std::string::npos) << header_message();
}

TEST(ChestCtDicom, TextXmlAndBrokenBareFilesBesideTheSlicesAreLeftOut) {
  // An export often holds more than slices (LIDC's folders hold their XML annotations). GDCM
  // reads a file without a Part 10 header as a bare data set and allocates what its lengths
  // claim (a text file's first bytes claim about 1.9 GB), so such files are left out of the
  // listing; the series reads as without them. Named alone, such a file is refused.
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const fs::path dir = testing::scratch_dir();
  for (int n = 0; n < 6; ++n)
    fs::create_symlink(testing::shared_data(kChest) / dicom_name(kLowestTen[n]), dir / dicom_name(kLowestTen[n]));
  const ScalarVolume alone = read_scan(dir);
  std::ofstream(dir / "README.txt") << "This is a readme for the export.\n";
  std::ofstream(dir / "069.xml") << "<?xml version=\"1.0\"?>\n<LidcReadMessage></LidcReadMessage>\n";
  // (a bare data set whose second element claims 805 MB: fuzz-dicom's finding)
  const std::string bare("\x2d\0\0\0OV\0\0\0\0\0\0\0\0\0\0\0\x3f\0\x30" "028|1051\0\0\0\0\0" "00zzzzzzD#ICM", 46);
  std::ofstream(dir / "odd.bin", std::ios::binary) << bare;
  const ScalarVolume with_others = read_scan(dir);
  EXPECT_EQ(with_others.geometry.dims, alone.geometry.dims);
  EXPECT_EQ(with_others.voxels, alone.voxels);
  EXPECT_EQ(read_image_info(dir).series_files.size(), 6u);
  EXPECT_THROW(require_dicom_lengths_within_file(dir / "odd.bin"), InputError);
}

TEST(ChestCtDicom, VoxelsAreHounsfieldUnitsWithAirNearMinus1000) {
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const ScalarVolume ct = read_scan(testing::shared_data(kChest));
  EXPECT_EQ(ct.geometry.dims, (Index3{512, 512, 275}));
  EXPECT_NEAR(ct.geometry.spacing_mm.z, 1.0, 1e-4);
  float lo = 1e9f, hi = -1e9f;
  int64_t air = 0, bone = 0;
  for (float v : ct.voxels) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
    air += (v >= -1050 && v <= -950);
    bone += v > 400;
  }
  EXPECT_NEAR(lo, -1000, 50);  // air outside the body, clipped at -1000 by the scanner
  EXPECT_GT(hi, 1000);          // cortical bone
  EXPECT_GT(static_cast<double>(air) / static_cast<double>(ct.voxels.size()), 0.2);
  EXPECT_GT(bone, 100000);
  // A corner voxel is air outside the body.
  EXPECT_NEAR(ct.voxels.front(), -1000, 50);

  // Slices are sorted by position, not by file name: the ten lowest slices' files, linked
  // under names in a scrambled order, read as a series; each of its slices must be a slice of
  // the full series, in increasing k.
  const fs::path dir = testing::scratch_dir();
  for (int n = 0; n < 10; ++n) {
    char dst[32];
    const std::string src = dicom_name(kLowestTen[n]);
    std::snprintf(dst, sizeof dst, "slice-%02d.dcm", (7 * n + 3) % 10);
    fs::create_symlink(testing::shared_data(kChest) / src, dir / dst);
  }
  const ScalarVolume part = read_scan(dir);
  ASSERT_EQ(part.geometry.dims, (Index3{512, 512, 10}));
  const size_t slice = 512 * 512;
  int64_t previous = -1, first = -1;
  for (size_t k = 0; k < 10; ++k) {
    int64_t match = -1;
    for (size_t full = 0; full < 275 && match < 0; ++full) {
      if (std::equal(part.voxels.begin() + static_cast<std::ptrdiff_t>(k * slice),
                     part.voxels.begin() + static_cast<std::ptrdiff_t>((k + 1) * slice),
                     ct.voxels.begin() + static_cast<std::ptrdiff_t>(full * slice)))
        match = static_cast<int64_t>(full);
    }
    ASSERT_GE(match, 0) << "slice " << k << " of the subset is no slice of the full series";
    EXPECT_GT(match, previous) << "slice " << k;
    previous = match;
    if (k == 0) first = match;
  }
  // Its origin is the position of its lowest slice (k grows along +z).
  EXPECT_NEAR(part.geometry.origin_mm.z,
              ct.geometry.origin_mm.z + static_cast<double>(first) * ct.geometry.spacing_mm.z, 1e-3);
  EXPECT_NEAR(part.geometry.direction[8], 1.0, 1e-6);
}

TEST(ChestCtDicom, OneFileReadsItsSeriesHeader) {
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  const ImageInfo info = read_image_info(testing::shared_data(kChest) / "000001.dcm");
  EXPECT_EQ(info.geometry.dims, (Index3{512, 512, 275}));
}

}  // namespace
}  // namespace skelnav
