// `skelnav phantom`: writes the volume, the mask and the truth; refuses bad options
// with exit status 2 and leaves no file behind; never overwrites without --force.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::scratch_dir;

// Built by appending: GCC 12 warns (-Wrestrict, a false positive) on "'" + p.string() + "'" here.
std::string q(const fs::path& p) {
  std::string quoted(1, '\'');
  quoted += p.string();
  quoted += '\'';
  return quoted;
}

TEST(PhantomCli, WritesVolumeMaskAndTruth) {
  const fs::path dir = scratch_dir();
  const fs::path ct = dir / "colon.nrrd", mask = dir / "lumen.nii.gz", truth = dir / "truth.json";
  const auto r = run_cli("phantom colon -o " + q(ct) + " --mask " + q(mask) + " --truth " + q(truth) +
                         " --scale 0.25 --seed 3 --threads 2");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("colon phantom (seed 3"), std::string::npos) << r.output;
  const Phantom expected = make_colon_phantom({.seed = 3, .scale = 0.25});
  // The CT as a scanner stores it: whole HU in int16.
  EXPECT_EQ(read_image_info(ct).component_type, "int16");
  const ScalarVolume read = read_scan(ct);
  EXPECT_TRUE(same_grid(read.geometry, expected.ct.geometry));
  ASSERT_EQ(read.voxels.size(), expected.ct.voxels.size());
  for (size_t v = 0; v < read.voxels.size(); ++v)
    ASSERT_EQ(read.voxels[v], std::round(expected.ct.voxels[v])) << "voxel " << v;
  const ScalarVolume m = read_scan(mask);
  int64_t lumen = 0, expected_lumen = 0;
  for (const float v : m.voxels) lumen += v > 0.5f;
  for (const uint8_t v : expected.lumen.voxels) expected_lumen += v;
  EXPECT_EQ(lumen, expected_lumen);
  std::ifstream f(truth);
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["kind"], "colon");
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["lumen_voxels"], expected_lumen);
  EXPECT_EQ(j["curves"][0]["xyz_mm"].size(), expected.truth.curves[0].points_mm.size());
}

TEST(PhantomCli, Float32KeepsTheGeneratorsValues) {
  const fs::path dir = scratch_dir();
  const fs::path ct = dir / "colon.mha";
  const auto r = run_cli("phantom colon -o " + q(ct) + " --ct-type float32 --scale 0.25 --seed 3 --quiet");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(read_image_info(ct).component_type, "float32");
  const Phantom expected = make_colon_phantom({.seed = 3, .scale = 0.25});
  const ScalarVolume read = read_scan(ct);
  ASSERT_EQ(read.voxels.size(), expected.ct.voxels.size());
  for (size_t v = 0; v < read.voxels.size(); ++v) ASSERT_EQ(read.voxels[v], expected.ct.voxels[v]) << "voxel " << v;
  const auto bad = run_cli("phantom colon -o " + q(dir / "x.nrrd") + " --ct-type int8 --scale 0.25");
  EXPECT_EQ(bad.exit_status, 2) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "x.nrrd"));
}

TEST(PhantomCli, TreeAndRibcageOptions) {
  const fs::path dir = scratch_dir();
  auto r = run_cli("phantom tree -o " + q(dir / "tree.mha") + " --truth " + q(dir / "tree.json") +
                   " --levels 2 --scale 0.4 --quiet");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  std::ifstream f(dir / "tree.json");
  EXPECT_EQ(nlohmann::json::parse(f)["tips_mm"].size(), 4u);
  r = run_cli("phantom ribcage -o " + q(dir / "rib.nrrd") + " --ribs 12 --scale 0.25 --quiet");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "rib.nrrd"));
}

TEST(PhantomCli, RefusesBadOptionsWithoutLeavingFiles) {
  const fs::path dir = scratch_dir();
  const fs::path out = dir / "x.nrrd";
  const std::vector<std::string> bad_commands{"phantom liver -o " + q(out), "phantom colon -o " + q(out) + " --scale 0",
                                "phantom colon -o " + q(out) + " --scale -2", "phantom colon -o " + q(dir / "x.png"),
                                "phantom ribcage -o " + q(out) + " --ribs 23 --scale 0.25",
                                "phantom tree -o " + q(out) + " --levels 9",
                                "phantom colon -o " + q(out) + " --truth " + q(dir / "t.txt"),
                                "phantom colon -o " + q(dir / "missing" / "x.nrrd"), "phantom colon",
                                // Options of another kind would be ignored.
                                "phantom colon -o " + q(out) + " --levels 2 --scale 0.25",
                                "phantom tree -o " + q(out) + " --ribs 4 --scale 0.25",
                                // Voxels wider than the widest lumen: nothing resolved.
                                "phantom tree -o " + q(out) + " --scale 0.05"};
  for (const std::string& bad : bad_commands) {
    const auto r = run_cli(bad);
    EXPECT_EQ(r.exit_status, 2) << bad << "\n" << r.output;
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "a refused command left a file behind";
}

// A scale whose voxels are wider than the thinnest lumen is allowed, with a note that names the
// scale that resolves it; one that resolves everything has no note.
TEST(PhantomCli, NotesAScaleTooCoarseForTheThinnestLumen) {
  const fs::path dir = scratch_dir();
  auto r = run_cli("phantom tree -o " + q(dir / "tree.nrrd") + " --scale 0.3");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("wider than the thinnest lumen"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("or more resolves it"), std::string::npos) << r.output;
  r = run_cli("phantom colon -o " + q(dir / "colon.nrrd") + " --scale 0.25");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("note:"), std::string::npos) << r.output;
  r = run_cli("phantom tree -o " + q(dir / "coarse.nrrd") + " --scale 0.05");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("use --scale 0.1 or more"), std::string::npos) << r.output;
}

TEST(PhantomCli, NeverOverwritesWithoutForce) {
  const fs::path dir = scratch_dir();
  const fs::path out = dir / "colon.nrrd", truth = dir / "t.json";
  { std::ofstream(truth) << "keep"; }
  auto r = run_cli("phantom colon -o " + q(out) + " --truth " + q(truth) + " --scale 0.25");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_FALSE(fs::exists(out));
  std::ifstream f(truth);
  std::string content;
  f >> content;
  EXPECT_EQ(content, "keep");
  r = run_cli("phantom colon -o " + q(out) + " --truth " + q(truth) + " --scale 0.25 --force --quiet");
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out));
}

}  // namespace
}  // namespace skelnav
