// `skelnav region`: every mode on generated scans with known answers, the written
// mask (scan geometry, exact voxels) and JSON report, the colon's 3 components, and
// every error: exit status 2, a message, no output file left behind.

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void fill_box(ScalarVolume& v, const Index3& lo, const Index3& hi, float value) {
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i) v.at(i, j, k) = value;
}

Geometry scan_grid() {
  Geometry g;
  g.dims = {30, 24, 20};
  g.spacing_mm = {0.8, 0.8, 1.5};
  g.origin_mm = {-12, -9.6, 40};
  return g;
}

// A body (40 HU) in air, holding an air tube (6x4x... voxels) and a small air pocket.
ScalarVolume phantom_scan() {
  ScalarVolume s(scan_grid(), -1000.0f);
  fill_box(s, {2, 2, 2}, {27, 21, 17}, 40);
  fill_box(s, {5, 10, 5}, {24, 13, 8}, -1000);  // tube 20x4x4 = 320
  fill_box(s, {8, 4, 12}, {10, 6, 14}, -990);   // pocket 27
  return s;
}

// Mask with three components: 320 (tube), 27 (pocket), 8 (a label-2 speck).
ScalarVolume phantom_mask() {
  ScalarVolume m(scan_grid(), 0.0f);
  fill_box(m, {5, 10, 5}, {24, 13, 8}, 1);
  fill_box(m, {8, 4, 12}, {10, 6, 14}, 1);
  fill_box(m, {20, 18, 15}, {21, 19, 16}, 2);
  return m;
}

struct Fixture {
  fs::path dir, scan, mask;
};

Fixture make_fixture() {
  Fixture f;
  f.dir = testing::scratch_dir();
  f.scan = f.dir / "scan.nii.gz";
  f.mask = f.dir / "mask.nrrd";
  write_volume(phantom_scan(), f.scan);
  write_volume(phantom_mask(), f.mask);
  return f;
}

int64_t count_nonzero(const ScalarVolume& v, float value = 0) {
  int64_t n = 0;
  for (float x : v.voxels) n += value == 0 ? (x != 0) : (x == value);
  return n;
}

int files_in(const fs::path& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(RegionCommand, MaskWithSeveralComponentsSaysSoAndUsesTheLargest) {
  const Fixture f = make_fixture();
  const auto r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.mask) + " -o " + q(f.dir / "out.mha") +
                                  " --json " + q(f.dir / "report.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "3 components (26-connected); using the largest (320 voxels); pass --all-components"))
      << r.output;
  const ScalarVolume out = read_scan(f.dir / "out.mha");
  EXPECT_TRUE(same_grid(out.geometry, scan_grid(), 1e-5));
  EXPECT_EQ(count_nonzero(out), 320);
  const ScalarVolume mask = phantom_mask();
  for (size_t i = 0; i < out.voxels.size(); ++i)
    if (out.voxels[i] != 0) {
      ASSERT_EQ(mask.voxels[i], 1.0f);
    }

  std::ifstream in(f.dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["format"], "skelnav-region-report");
  EXPECT_EQ(j["mode"], "mask");
  ASSERT_EQ(j["components"].size(), 3u);
  ASSERT_EQ(j["selected"].size(), 1u);
  EXPECT_EQ(j["selected"][0]["voxels"], 320);
  EXPECT_EQ(j["region_voxels"], 320);
  EXPECT_EQ(j["selected"][0]["min_ijk"], nlohmann::json::array({5, 10, 5}));
}

TEST(RegionCommand, AMaskWithoutAFileIsTheInputItself) {
  const Fixture f = make_fixture();
  const auto r = testing::run_cli("region " + q(f.mask) + " --mask --json " + q(f.dir / "report.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "mask mask.nrrd: 3 components (26-connected); using the largest (320 voxels)"))
      << r.output;
  std::ifstream in(f.dir / "report.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["options"]["mask"], f.mask.string());
  EXPECT_EQ(j["region_voxels"], 320);
  const auto label = testing::run_cli("region " + q(f.mask) + " --mask --label 2");
  ASSERT_EQ(label.exit_status, 0) << label.output;
  EXPECT_TRUE(contains(label.output, "label 2 of mask mask.nrrd: 1 component (26-connected), 8 voxels"))
      << label.output;
}

TEST(RegionCommand, AllComponentsWritesOneLabelPerComponentLargestFirst) {
  const Fixture f = make_fixture();
  const auto r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.mask) +
                                  " --all-components --min-component-voxels 5 -o " + q(f.dir / "all.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "using 3 of them")) << r.output;
  const ScalarVolume out = read_scan(f.dir / "all.nrrd");
  EXPECT_EQ(count_nonzero(out, 1), 320);
  EXPECT_EQ(count_nonzero(out, 2), 27);
  EXPECT_EQ(count_nonzero(out, 3), 8);
}

TEST(RegionCommand, LabelMode) {
  const Fixture f = make_fixture();
  auto r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.mask) + " --label 2 -o " + q(f.dir / "l.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "label 2 of mask mask.nrrd: 1 component (26-connected), 8 voxels")) << r.output;
  EXPECT_EQ(count_nonzero(read_scan(f.dir / "l.nrrd")), 8);
}

TEST(RegionCommand, LabelsAboveTwoTo24StayDistinct) {
  // Read through float32, labels 16777216 and 16777217 were the same value: --label 16777217
  // took both boxes.
  const Fixture f = make_fixture();
  const Geometry g = scan_grid();
  std::vector<uint32_t> labels(static_cast<size_t>(g.voxel_count()), 0);
  auto box = [&](const Index3& lo, const Index3& hi, uint32_t value) {
    for (int64_t k = lo[2]; k <= hi[2]; ++k)
      for (int64_t j = lo[1]; j <= hi[1]; ++j)
        for (int64_t i = lo[0]; i <= hi[0]; ++i) labels[static_cast<size_t>(g.linear_index(i, j, k))] = value;
  };
  box({5, 10, 5}, {24, 13, 8}, 16777216);   // 320 voxels
  box({8, 4, 12}, {10, 6, 14}, 16777217);   // 27 voxels
  // A uint32 NRRD on the scan's grid (identity direction).
  std::string text = "NRRD0004\ntype: uint32\ndimension: 3\nspace: left-posterior-superior\nsizes: 30 24 20\n"
                     "space directions: (0.8,0,0) (0,0.8,0) (0,0,1.5)\nspace origin: (-12,-9.6,40)\n"
                     "encoding: raw\nendian: little\n\n";
  const size_t at = text.size();
  text.resize(at + labels.size() * 4);
  std::memcpy(text.data() + at, labels.data(), labels.size() * 4);  // (x86: little-endian)
  std::ofstream(f.dir / "labels.nrrd", std::ios::binary) << text;
  auto r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.dir / "labels.nrrd") + " --label 16777217 -o " +
                            q(f.dir / "l.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "label 16777217 of mask labels.nrrd: 1 component (26-connected), 27 voxels"))
      << r.output;
  EXPECT_EQ(count_nonzero(read_scan(f.dir / "l.nrrd")), 27);
  r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.dir / "labels.nrrd") + " --label 16777218 -o " +
                       q(f.dir / "none.nrrd"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "values present: 0, 16777216, 16777217")) << r.output;
}

TEST(RegionCommand, SaysWhenAMaskHoldsSeveralLabelsOrFractions) {
  // Taken as "every nonzero voxel", labels that touch merge and a soft mask becomes its support.
  const Fixture f = make_fixture();
  auto r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.mask));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "note: the mask holds several labels (1, 2); all of them are taken as one region: "
                                 "pass --label N")) << r.output;
  r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.mask) + " --label 1");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_FALSE(contains(r.output, "note: the mask holds")) << r.output;
  ScalarVolume soft = phantom_mask();
  for (float& x : soft.voxels) x = x != 0 ? 0.6f : 0.4f;
  write_volume(soft, f.dir / "soft.nrrd");
  r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.dir / "soft.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "note: the mask holds values that are not whole numbers (0.4 to 0.6)")) << r.output;
}

TEST(RegionCommand, AutoLumenNamesALargerAirComponentItDroppedAtTheBorder) {
  // The tube runs to the scan's last slice (a lumen cut by the scan's edge): auto-lumen drops it
  // with the outside air and keeps the pocket, and must say so.
  const Fixture f = make_fixture();
  ScalarVolume s = phantom_scan();
  fill_box(s, {2, 2, 18}, {27, 21, 19}, 40);      // the body reaches the last slice
  fill_box(s, {5, 10, 5}, {8, 13, 19}, -1000);   // and the tube runs through it
  write_volume(s, f.dir / "cut.nrrd");
  auto r = testing::run_cli("region " + q(f.dir / "cut.nrrd") + " --auto-lumen");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "1 component (26-connected), 27 voxels")) << r.output;
  EXPECT_TRUE(contains(r.output, "note: 1 dropped air component touching the scan's border, besides the outside air, "
                                 "is larger than the one kept")) << r.output;
  // Without the cut: no note.
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_FALSE(contains(r.output, "dropped air component")) << r.output;
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen --air-max nan");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--air-max: 'nan' is not a finite number")) << r.output;
}

TEST(RegionCommand, AMaskWithHolesIsNotedAndFilledOnRequestAndAWholeScanRegionIsNoted) {
  const Fixture f = make_fixture();
  ScalarVolume holed = phantom_mask();
  holed.at(12, 11, 6) = 0;  // inside the tube (5..24, 10..13, 5..8)
  holed.at(18, 12, 7) = 0;
  write_volume(holed, f.dir / "holed.nrrd");
  auto r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.dir / "holed.nrrd") + " --label 1 -o " +
                            q(f.dir / "h.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "note: the mask encloses 2 voxels that are not in it (holes)")) << r.output;
  EXPECT_EQ(count_nonzero(read_scan(f.dir / "h.nrrd")), 318);
  r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.dir / "holed.nrrd") + " --label 1 --fill-holes -o " +
                       q(f.dir / "filled.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "filled 2 voxels the mask encloses (holes) (--fill-holes)")) << r.output;
  EXPECT_EQ(count_nonzero(read_scan(f.dir / "filled.nrrd")), 320);
  r = testing::run_cli("region " + q(f.scan) + " --threshold=-1024:-900 --seed 10,11,6 --fill-holes");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--fill-holes is for --mask")) << r.output;
  // A mask of the whole volume.
  write_volume(ScalarVolume(scan_grid(), 1.0f), f.dir / "all.nrrd");
  r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.dir / "all.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "note: the region reaches all six faces of the scan and holds 100% of it")) << r.output;
  r = testing::run_cli("region " + q(f.scan) + " --mask " + q(f.mask) + " --label 1");
  EXPECT_FALSE(contains(r.output, "all six faces")) << r.output;
  EXPECT_FALSE(contains(r.output, "holes")) << r.output;
}

TEST(RegionCommand, ThresholdAndSeedInVoxelsOrMillimetres) {
  const Fixture f = make_fixture();
  auto r = testing::run_cli("region " + q(f.scan) + " --threshold -1024:-900 --seed 10,11,6 -o " + q(f.dir / "t.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "1 component (26-connected), 320 voxels")) << r.output;
  EXPECT_EQ(count_nonzero(read_scan(f.dir / "t.nrrd")), 320);
  // The same voxel in mm: origin + spacing * ijk (identity direction).
  const Vec3 p = scan_grid().index_to_mm({10, 11, 6});
  r = testing::run_cli("region " + q(f.scan) + " --threshold=-1024:-900 --seed-mm " + std::to_string(p.x) + "," +
                       std::to_string(p.y) + "," + std::to_string(p.z) + " --connectivity 6 -q");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(r.output.empty()) << r.output;  // --quiet
}

TEST(RegionCommand, AutoLumenKeepsAirInsideTheBody) {
  const Fixture f = make_fixture();
  auto r = testing::run_cli("region " + q(f.scan) + " --auto-lumen --all-components --min-component-voxels 10 -o " +
                            q(f.dir / "lumen.nii.gz"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "1 border-touching air components dropped")) << r.output;
  const ScalarVolume out = read_scan(f.dir / "lumen.nii.gz");
  EXPECT_EQ(count_nonzero(out, 1), 320);
  EXPECT_EQ(count_nonzero(out, 2), 27);
}

TEST(RegionCommand, OutputsAreNotOverwrittenWithoutForce) {
  const Fixture f = make_fixture();
  std::ofstream(f.dir / "exists.nrrd") << "keep me";
  auto r = testing::run_cli("region " + q(f.scan) + " --auto-lumen -o " + q(f.dir / "exists.nrrd"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "already exists")) << r.output;
  std::ifstream in(f.dir / "exists.nrrd");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "keep me");
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen --force -o " + q(f.dir / "exists.nrrd"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(count_nonzero(read_scan(f.dir / "exists.nrrd")), 320);
}

// Issue 28: a detached header's data file is an output too; a user's file of that name is
// never replaced without --force, and then nothing at all is written.
TEST(RegionCommand, ADetachedDataFileIsNotOverwrittenWithoutForce) {
  const Fixture f = make_fixture();
  const fs::path sub = f.dir / "detached";
  fs::create_directory(sub);
  auto r = testing::run_cli("region " + q(f.scan) + " --auto-lumen -q -o " + q(sub / "out.nhdr"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  std::string data_file;
  for (const auto& e : fs::directory_iterator(sub))
    if (e.path().filename() != "out.nhdr") data_file = e.path().filename().string();
  ASSERT_FALSE(data_file.empty()) << "the .nhdr writer wrote no data file beside it";
  fs::remove(sub / "out.nhdr");
  std::ofstream(sub / data_file) << "the user's own";
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen -q -o " + q(sub / "out.nhdr") + " --json " +
                       q(sub / "out.json"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_TRUE(contains(r.output, data_file + " exists")) << r.output;
  EXPECT_EQ(testing::read_text(sub / data_file), "the user's own");
  EXPECT_FALSE(fs::exists(sub / "out.nhdr"));
  EXPECT_FALSE(fs::exists(sub / "out.json")) << "outputs appear all or none";
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(sub)) ++entries;
  EXPECT_EQ(entries, 1) << "a staging folder was left behind";
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen -q --force -o " + q(sub / "out.nhdr"));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(count_nonzero(read_scan(sub / "out.nhdr")), 320);
}

struct BadCase {
  const char* name;
  std::string args;      // after "region SCAN"
  const char* message;   // part of the expected message
};

TEST(RegionCommand, EveryBadInputExitsWith2AndLeavesNoOutput) {
  const Fixture f = make_fixture();
  ScalarVolume empty(scan_grid(), 0.0f);
  write_volume(empty, f.dir / "empty.nrrd");
  Geometry other = scan_grid();
  other.dims = {10, 10, 10};
  write_volume(ScalarVolume(other, 1.0f), f.dir / "other.nrrd");
  Geometry spaced = scan_grid();  // the same dims: only the spacing tells the grids apart
  spaced.spacing_mm.z *= 1.05;
  write_volume(ScalarVolume(spaced, 1.0f), f.dir / "spaced.nrrd");
  const std::string out = " -o " + q(f.dir / "out.nrrd") + " --json " + q(f.dir / "out.json");
  const std::vector<BadCase> cases = {
      {"no mode", "", "no navigable region given; choose exactly one region mode"},
      {"two modes", " --auto-lumen --threshold -1024:-900 --seed 1,1,1", "several region modes given"},
      {"seed outside volume", " --threshold -1024:-900 --seed 30,5,5", "seed (30,5,5) lies outside the volume"},
      {"seed mm outside", " --threshold -1024:-900 --seed-mm 500,0,0", "lies outside the volume"},
      {"seed outside window", " --threshold -1024:-600 --seed 3,3,3",
       "seed (3,3,3) has 40 HU, above the -600 HU upper threshold"},
      {"window selects nothing", " --threshold 500:900 --seed 3,3,3", "selects no voxel"},
      {"empty window", " --threshold -600:-1024 --seed 3,3,3", "is empty"},
      {"bad window", " --threshold -600 --seed 3,3,3", "expected LO:HI"},
      {"bad seed", " --threshold -1024:-900 --seed 3,3", "three voxel indices"},
      {"threshold without seed", " --threshold -1024:-900", "needs a seed"},
      {"seed without threshold", " --seed 3,3,3", "need --threshold"},
      {"label absent", " --mask " + q(f.mask) + " --label 7", "label 7 is not present"},
      {"label without mask", " --auto-lumen --label 2", "--label needs --mask"},
      {"empty mask", " --mask " + q(f.dir / "empty.nrrd"), "no nonzero voxel"},
      {"mask on another grid", " --mask " + q(f.dir / "other.nrrd"), "is not on the grid"},
      {"mask with another spacing", " --mask " + q(f.dir / "spaced.nrrd"), "their spacing differs"},
      {"missing mask", " --mask " + q(f.dir / "absent.nrrd"), "does not exist"},
      {"no air inside", " --auto-lumen --air-max -1001", "no air voxel"},
      {"too small", " --auto-lumen --all-components --min-component-voxels 5000", "lower --min-component-voxels"},
      {"bad connectivity", " --auto-lumen --connectivity 5", "connectivity"},
  };
  for (const BadCase& c : cases) {
    const auto r = testing::run_cli("region " + q(f.scan) + c.args + out);
    EXPECT_EQ(r.exit_status, 2) << c.name << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.message)) << c.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(f.dir / "out.nrrd")) << c.name;
    EXPECT_FALSE(fs::exists(f.dir / "out.json")) << c.name;
    EXPECT_EQ(files_in(f.dir), 5) << c.name;  // scan, mask, empty, other, spaced: nothing else
  }
  // Missing input, unknown output extension, missing output folder.
  auto r = testing::run_cli("region " + q(f.dir / "absent.nii.gz") + " --auto-lumen" + out);
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "does not exist")) << r.output;
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen -o " + q(f.dir / "out.vtk"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "unknown extension")) << r.output;
  r = testing::run_cli("region " + q(f.scan) + " --auto-lumen -o " + q(f.dir / "no" / "out.nrrd"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_TRUE(contains(r.output, "does not exist")) << r.output;
  EXPECT_EQ(files_in(f.dir), 5);
}

TEST(RegionCommand, OutputsAreIdenticalForAnyThreadCount) {
  const Fixture f = make_fixture();
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  // Same output names in two folders (the report names its mask file).
  for (const char* threads : {"1", "2"}) {
    fs::create_directories(f.dir / threads);
    fs::current_path(f.dir / threads);
    const auto r = testing::run_cli("region " + q(f.scan) +
                                    " --auto-lumen --all-components --min-component-voxels 1 --threads " + threads +
                                    " -o t.nrrd --json t.json");
    ASSERT_EQ(r.exit_status, 0) << r.output;
  }
  fs::current_path(f.dir);
  EXPECT_EQ(bytes(f.dir / "1" / "t.nrrd"), bytes(f.dir / "2" / "t.nrrd"));
  EXPECT_EQ(bytes(f.dir / "1" / "t.json"), bytes(f.dir / "2" / "t.json"));
}

TEST(RegionCommand, ColonMaskReportsItsThreeComponents) {
  SKELNAV_REQUIRE_SHARED_DATA("totalsegmentator-example/masks/colon.nii.gz");
  const auto r = testing::run_cli("region " + q(testing::shared_data("totalsegmentator-example/ct.nii.gz")) +
                                  " --mask " + q(testing::shared_data("totalsegmentator-example/masks/colon.nii.gz")));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "mask colon.nii.gz: 3 components (26-connected); using the largest (54115 voxels)"))
      << r.output;
}

}  // namespace
}  // namespace skelnav
