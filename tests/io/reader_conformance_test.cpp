// The readers' conformance suite (issue 29), table-driven: conformance_files.py writes small
// files with the ecosystem's own writers (nibabel: NIfTI-1 and NIfTI-2; pydicom: DICOM) and,
// byte by byte after their specifications, NRRD and MetaImage, over pixel type x byte order x
// encoding x orientation (axial, flipped, oblique), with the array that made each and the
// geometry nibabel/pydicom report. Each file must read back equal to its array (labels exact
// as int64 too) with that geometry; each broken variant must be refused by `skelnav info`
// with exit 2 and its message, in our words (no ITK/GDCM text, pointer, or source path).
// Our own writers are checked the same way: every extension, oblique and flipped grids.
// Needs python3-nibabel, python3-pydicom and gdcmconv (libgdcm-tools), from install-deps.sh.

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// The generated files, made once for the whole suite.
struct Suite {
  fs::path dir;
  nlohmann::json cases;
  std::string skip;     // why the files are not made: a package missing (the tests skip)
  std::string failure;  // why making them failed (the tests fail)
};

// Removes the suite's files at exit: nothing is left in the temporary folder.
struct RemovedAtExit {
  fs::path dir;
  ~RemovedAtExit() {
    std::error_code ignored;
    fs::remove_all(dir, ignored);
    fs::remove(dir.string() + ".log", ignored);
  }
};

const Suite& suite() {
  static const Suite s = [] {
    Suite out;
    out.dir = fs::temp_directory_path() / ("skelnav-conformance-" + std::to_string(::getpid()));
    fs::remove_all(out.dir);
    const fs::path script = fs::path(__FILE__).parent_path() / "conformance_files.py";
    const std::string command = "/usr/bin/python3 -W ignore " + testing::shell_quoted(script) + " " +
                                testing::shell_quoted(out.dir) + " > " + testing::shell_quoted(out.dir.string() + ".log") +
                                " 2>&1";
    if (std::system(("/usr/bin/python3 -c 'import nibabel, pydicom, numpy' 2>/dev/null && command -v gdcmconv >/dev/null")) != 0) {
      out.skip = "python3-nibabel, python3-pydicom and gdcmconv are needed (bash scripts/install-deps.sh)";
      return out;
    }
    if (std::system(command.c_str()) != 0) {
      out.failure = "conformance_files.py failed:\n" + testing::read_text(out.dir.string() + ".log");
      return out;
    }
    out.cases = nlohmann::json::parse(testing::read_text(out.dir / "cases.json"));
    return out;
  }();
  static const RemovedAtExit cleanup{s.dir};
  return s;
}

std::vector<double> expected_values(const fs::path& file) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  const auto bytes = static_cast<size_t>(in.tellg());
  std::vector<double> v(bytes / 8);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(bytes));
  return v;
}

bool has_prefix(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Checks every good case whose file starts with `prefix`; returns how many.
int check_good_cases(const std::string& prefix) {
  const Suite& s = suite();
  int checked = 0;
  for (const nlohmann::json& c : s.cases) {
    const std::string name = c["file"];
    if (!has_prefix(name, prefix) || c.contains("refused")) continue;
    SCOPED_TRACE(name + (c.contains("volume") ? " --volume " + std::to_string(c["volume"].get<int>()) : ""));
    ++checked;
    const fs::path path = s.dir / name;
    const ReadOptions options{.volume = c.contains("volume") ? c["volume"].get<int64_t>() : -1};
    try {
      const ImageInfo info = read_image_info(path, options);
      const nlohmann::json& g = c["geometry"];
      for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(info.geometry.dims[a], g["dims"][a].get<int64_t>()) << "axis " << a;
        EXPECT_NEAR(info.geometry.spacing_mm[a], g["spacing"][a].get<double>(), 1e-4) << "axis " << a;
        EXPECT_NEAR(info.geometry.origin_mm[a], g["origin"][a].get<double>(), 1e-4) << "axis " << a;
      }
      for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(info.geometry.direction[i], g["direction"][i].get<double>(), 1e-5) << i;
      if (c.contains("sizes")) {
        EXPECT_EQ(info.sizes, c["sizes"].get<std::vector<int64_t>>());
      }
      if (c.contains("note")) {
        bool noted = false;
        for (const std::string& n : info.notes) noted = noted || contains(n, c["note"].get<std::string>());
        EXPECT_TRUE(noted) << "no note with \"" << c["note"].get<std::string>() << "\"";
      }
      if (c.contains("values")) {
        EXPECT_TRUE(contains(info.values, c["values"].get<std::string>())) << info.values;
      }
      const std::string volume = c.contains("volume") ? ".v" + std::to_string(c["volume"].get<int>()) : "";
      const std::vector<double> want = expected_values(s.dir / (name + volume + ".expected"));
      const ScalarVolume scan = read_scan(path, options);
      if (scan.voxels.size() != want.size()) {
        ADD_FAILURE() << scan.voxels.size() << " voxels read, " << want.size() << " made";
        continue;
      }
      const bool dicom = has_prefix(name, "dicom");
      size_t wrong = 0;
      for (size_t i = 0; i < want.size(); ++i) {
        const float w = static_cast<float>(want[i]);
        // GDCM rescales in its own type: the same value to a float's precision.
        const bool same = dicom ? std::abs(scan.voxels[i] - w) <= 1e-6f * std::max(1.0f, std::abs(w)) : scan.voxels[i] == w;
        if (!same && wrong++ < 3) ADD_FAILURE() << "voxel " << i << ": read " << scan.voxels[i] << ", made " << w;
      }
      EXPECT_EQ(wrong, 0u) << "voxels differ from the array that made the file";
      if (c["integer"].get<bool>()) {
        const LabelVolume labels = read_labels(path, options);
        EXPECT_EQ(labels.voxels.size(), want.size());
        size_t wrong_labels = labels.voxels.size() == want.size() ? 0 : 1;
        for (size_t i = 0; i < want.size() && i < labels.voxels.size(); ++i)
          wrong_labels += labels.voxels[i] != static_cast<int64_t>(want[i]);
        EXPECT_EQ(wrong_labels, 0u) << "labels differ from the array that made the file";
      }
    } catch (const std::exception& e) {
      ADD_FAILURE() << "refused: " << e.what();
    }
  }
  return checked;
}

#define SKIP_WITHOUT_SUITE()                                    \
  do {                                                          \
    if (!suite().skip.empty()) GTEST_SKIP() << suite().skip;   \
    if (!suite().failure.empty()) FAIL() << suite().failure;   \
  } while (0)

TEST(ReaderConformance, NiftiOneAndTwoByNibabel) {
  SKIP_WITHOUT_SUITE();
  // 2 versions x 10 types x 2 byte orders x .nii/.nii.gz, the qform/sform rules, scaling, 4-D.
  EXPECT_GE(check_good_cases("nifti"), 2 * 10 * 2 * 2 + 6 + 2 + 4);
}

TEST(ReaderConformance, NrrdEveryEncodingAndByteOrder) {
  SKIP_WITHOUT_SUITE();
  EXPECT_GE(check_good_cases("nrrd_"), 10 * 9 + 2);  // type x (byte order x encoding), 4-D
  EXPECT_EQ(check_good_cases("detached.nhdr") + check_good_cases("skips.nhdr") + check_good_cases("tail.nhdr") +
                check_good_cases("nifti_payload.nhdr"),
            4);
}

TEST(ReaderConformance, MetaImageRawAndZlib) {
  SKIP_WITHOUT_SUITE();
  EXPECT_EQ(check_good_cases("meta_"), 10 * 2 * 2);
}

TEST(ReaderConformance, DicomByPydicom) {
  SKIP_WITHOUT_SUITE();
  // CT int16 (HU) axial and flipped, MR uint16 oblique with a rescale, CT int32 oblique, RT
  // dose uint32 (Gy): explicit little and big endian, implicit little endian.
  // And series without meta headers (little, big endian), and one re-encoded by gdcmconv as
  // JPEG 2000, JPEG-LS, RLE and lossless JPEG.
  EXPECT_EQ(check_good_cases("dicom_"), 5 * 3 + 2 + 1 + 4);
}

TEST(ReaderConformance, BrokenFilesAreRefusedInOurWords) {
  SKIP_WITHOUT_SUITE();
  int refused = 0;
  for (const nlohmann::json& c : suite().cases) {
    if (!c.contains("refused")) continue;
    const std::string name = c["file"];
    SCOPED_TRACE(name);
    ++refused;
    std::string args = "info " + testing::shell_quoted(suite().dir / name);
    if (c.contains("volume")) args += " --volume " + std::to_string(c["volume"].get<int>());
    const testing::CommandResult r = testing::run_cli_signalled(args, "KILL", 60);  // (a hang fails, not blocks)
    EXPECT_EQ(r.exit_status, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "skelnav: error: ")) << r.output;
    EXPECT_TRUE(contains(r.output, c["refused"].get<std::string>())) << "wanted: " << c["refused"] << "\n" << r.output;
    for (const char* library : {"ITK", "itk", "0x", ".cxx", ".c,", "WARNING", "Warning", "gdcm", "GDCM:", "nrrdLoad", "biff", "teem"})
      EXPECT_FALSE(contains(r.output, library)) << "library text \"" << library << "\" in: " << r.output;
  }
  EXPECT_GE(refused, 25);
}

TEST(ReaderConformance, OurWritersRoundTripObliqueAndFlippedGrids) {
  const fs::path dir = testing::scratch_dir();
  const double c = std::cos(0.5), s = std::sin(0.5);
  const std::vector<std::array<double, 9>> directions = {
      {1, 0, 0, 0, 1, 0, 0, 0, 1}, {-1, 0, 0, 0, 1, 0, 0, 0, -1}, {c, -s, 0, s * 0.8, c * 0.8, -0.6, s * 0.6, c * 0.6, 0.8}};
  for (const char* ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"}) {
    for (size_t d = 0; d < directions.size(); ++d) {
      SCOPED_TRACE(std::string(ext) + " direction " + std::to_string(d));
      Geometry g;
      g.dims = {5, 4, 3};
      g.spacing_mm = {0.5, 1.5, 2.25};
      g.origin_mm = {-12.5, 40.0, 7.75};
      g.direction = directions[d];
      ScalarVolume v(g);
      MaskVolume m(g);
      for (size_t i = 0; i < v.voxels.size(); ++i) {
        v.voxels[i] = static_cast<float>(i) * 1.25f - 30.0f;
        m.voxels[i] = static_cast<uint8_t>(i % 3);
      }
      const fs::path scan = dir / ("scan-" + std::to_string(d) + ext), mask = dir / ("mask-" + std::to_string(d) + ext);
      write_volume(v, scan);
      write_volume(m, mask);
      const ScalarVolume back = read_scan(scan);
      EXPECT_EQ(back.voxels, v.voxels);
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(back.geometry.spacing_mm[a], g.spacing_mm[a], 1e-5);
        EXPECT_NEAR(back.geometry.origin_mm[a], g.origin_mm[a], 1e-4);
      }
      for (size_t i = 0; i < 9; ++i) EXPECT_NEAR(back.geometry.direction[i], g.direction[i], 1e-5) << i;
      const LabelVolume labels = read_labels(mask);
      for (size_t i = 0; i < m.voxels.size(); ++i) ASSERT_EQ(labels.voxels[i], m.voxels[i]) << i;
    }
  }
}

TEST(ReaderConformance, ChestCtSeriesIsTheSameForAnyThreadCount) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const fs::path folder = testing::shared_data("lidc-idri-0314-chest-ct/dicom");
  RunContext one, two;
  one.threads = 1;
  two.threads = 2;
  const ScalarVolume a = read_scan(folder, {}, one);
  const ScalarVolume b = read_scan(folder, {}, two);
  EXPECT_EQ(a.voxels, b.voxels);
}

}  // namespace
}  // namespace skelnav
