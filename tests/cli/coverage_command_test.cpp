// `skelnav coverage` with the tour of the missed patches (issue 26), through the binary: on a
// colon phantom with haustral folds (scale 0.3) the report's "with_tour" counts at least what
// both flights saw, the --tour-out file is a poses file whose frames `skelnav render --pose F
// --frame N` renders, and the outputs are checked and published together. A region whose
// inside is not air (the phantom's lumen filled with fluid; the TotalSegmentator colon) is
// refused by coverage with exit status 2 and warned about by render and flythrough.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "skelnav/io/image_io.hpp"
#include "skelnav/io/png_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) { return testing::shell_quoted(p); }

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(testing::read_text(p)); }

TEST(CoverageCommand, TourOfTheMissedPatchesOnAColonPhantom) {
  const fs::path dir = testing::scratch_dir();
  const fs::path ct = dir / "colon.nrrd", lumen = dir / "lumen.nrrd";
  auto r = testing::run_cli("phantom colon --scale 0.3 -q -o " + q(ct) + " --mask " + q(lumen));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const std::string base = "coverage " + q(ct) + " --mask " + q(lumen) + " --source-side lowest-slice --threads 2 ";
  r = testing::run_cli(base + "-o " + q(dir / "cov.json") + " --tour-out " + q(dir / "tour.poses.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("with tour"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote " + (dir / "tour.poses.json").string()), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;  // an air lumen
  const nlohmann::json cov = read_json(dir / "cov.json");
  ASSERT_TRUE(cov.contains("with_tour")) << cov.dump(1);
  const nlohmann::json& with = cov["with_tour"];
  const double both = cov["both"]["percent_seen"], toured = with["percent_seen"];
  std::printf("colon phantom 0.3 (coverage command): both ways %.2f%%, with the tour %.2f%% (%zu stops, %d frames)\n",
              both, toured, with["stops"].size(), with["tour_frames"].get<int>());
  EXPECT_TRUE(cov["lumen"]["air"].get<bool>());
  EXPECT_LT(cov["lumen"]["median_hu"].get<double>(), -500);
  // The folds hide some wall from both flights; the tour shows it (the target: 99%).
  EXPECT_LT(both, 99.0);
  EXPECT_GE(toured, both);
  EXPECT_GE(toured, 99.0) << "both ways " << both << "%";
  EXPECT_NEAR(with["percent_seen_flights"].get<double>(), both, 1e-9);
  EXPECT_EQ(with["flights"], "both");
  EXPECT_LE(with["missed_patches"].size(), cov["both"]["missed_patches"].size());
  EXPECT_EQ(with["frames"].get<int64_t>(),
            cov["antegrade"]["frames"].get<int64_t>() + cov["retrograde"]["frames"].get<int64_t>() +
                with["tour_frames"].get<int64_t>());
  ASSERT_FALSE(with["stops"].empty());

  // The tour file: the `navigate` poses format, every camera inside the region, the stops' frames in it.
  const nlohmann::json tour = read_json(dir / "tour.poses.json");
  EXPECT_EQ(tour["format"], "skelnav-camera-poses");
  ASSERT_EQ(tour["frames"].size(), with["tour_frames"].get<size_t>());
  for (const nlohmann::json& f : tour["frames"]) EXPECT_GT(f["dfb_mm"].get<double>(), 0) << f.dump();
  double last_arc = -1;
  for (const nlohmann::json& stop : with["stops"]) {
    EXPECT_GE(stop["leave_arc_mm"].get<double>(), last_arc);  // nearest first along the path
    last_arc = stop["leave_arc_mm"];
    EXPECT_GE(stop["patch_area_mm2"].get<double>(), 25.0);
    EXPECT_LE(stop["first_frame"].get<int64_t>() + stop["frame_count"].get<int64_t>(),
              static_cast<int64_t>(tour["frames"].size()));
  }
  // A frame of the first stop, at its viewpoint, renders from the tour file.
  const nlohmann::json& stop = with["stops"][0];
  const int64_t at_viewpoint = stop["first_frame"].get<int64_t>() + stop["frame_count"].get<int64_t>() / 2;
  const std::string render = "render " + q(ct) + " --mask " + q(lumen) + " --pose " + q(dir / "tour.poses.json") +
                             " --size 32x32 --no-overlay -q ";
  r = testing::run_cli(render + "--frame " + std::to_string(at_viewpoint) + " -o " + q(dir / "stop.png"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(read_png_rgba8(dir / "stop.png").width, 32);
  EXPECT_EQ(r.output.find("outside the navigable region"), std::string::npos) << r.output;
  r = testing::run_cli(render + "--frame " + std::to_string(tour["frames"].size()) + " -o " + q(dir / "past.png"));
  EXPECT_EQ(r.exit_status, 2) << r.output;

  // The outputs go together: an existing tour file stops the run before any work, and no report appears.
  r = testing::run_cli(base + "-o " + q(dir / "again.json") + " --tour-out " + q(dir / "tour.poses.json"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("tour.poses.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "again.json"));
  // The tour's options refused up front.
  r = testing::run_cli(base + "--tour-out " + q(dir / "t.png"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  r = testing::run_cli(base + "--no-tour --tour-out " + q(dir / "t.json"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "t.json"));
}

TEST(CoverageCommand, ARegionWhoseInsideIsNotAirIsRefusedAndWarnedAbout) {
  // The colon phantom with its lumen filled with fluid (10 HU): an organ mask around stool or water.
  const fs::path dir = testing::scratch_dir();
  const fs::path ct = dir / "colon.nrrd", lumen = dir / "lumen.nrrd", fluid = dir / "fluid.nrrd";
  auto r = testing::run_cli("phantom colon --scale 0.2 -q -o " + q(ct) + " --mask " + q(lumen));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  ScalarVolume scan = read_scan(ct);
  const ScalarVolume mask = read_scan(lumen);
  ASSERT_EQ(scan.voxels.size(), mask.voxels.size());
  for (size_t i = 0; i < scan.voxels.size(); ++i)
    if (mask.voxels[i] != 0) scan.voxels[i] = 10.0f;
  write_volume(scan, fluid);
  const std::string region = q(fluid) + " --mask " + q(lumen) + " ";
  r = testing::run_cli("coverage " + region + "-o " + q(dir / "cov.json") + " --tour-out " + q(dir / "tour.json"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("not air (median 10 HU"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--auto-lumen"), std::string::npos) << r.output;  // what to do
  EXPECT_FALSE(fs::exists(dir / "cov.json"));
  EXPECT_FALSE(fs::exists(dir / "tour.json"));
  // --allow-non-air counts it anyway, saying so, and the report records the contents.
  r = testing::run_cli("coverage " + region + "--allow-non-air --no-tour --depth-size 32 --fps 2 -o " +
                       q(dir / "forced.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("counted anyway"), std::string::npos) << r.output;
  const nlohmann::json forced = read_json(dir / "forced.json");
  EXPECT_FALSE(forced["lumen"]["air"].get<bool>());
  EXPECT_FALSE(forced.contains("with_tour"));
  // The air lumen of the same phantom is counted without a word.
  r = testing::run_cli("coverage " + q(ct) + " --mask " + q(lumen) + " --no-tour --depth-size 32 --fps 2");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("not air"), std::string::npos) << r.output;

  // render: a warning and the soft preset unless a preset was chosen; the air lumen: no warning.
  const std::string render = "render " + region + "--at-dfs 20 --size 24x24 --no-overlay ";
  r = testing::run_cli(render + "-o " + q(dir / "soft.png"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: the region's inside is not air"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--preset soft instead of endoluminal"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("24x24, soft,"), std::string::npos) << r.output;
  r = testing::run_cli(render + "--preset endoluminal -o " + q(dir / "endo.png"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("rendering with endoluminal as asked"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("24x24, endoluminal,"), std::string::npos) << r.output;
  r = testing::run_cli("render " + q(ct) + " --mask " + q(lumen) + " --at-dfs 20 --size 24x24 --no-overlay -o " +
                       q(dir / "air.png"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("not air"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("24x24, endoluminal,"), std::string::npos) << r.output;
  // flythrough: the same warning (a few small frames).
  r = testing::run_cli("flythrough " + region + "--size 16x16 --fps 1 --speed 100 --no-overlay -o " +
                       q(dir / "frames"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: the region's inside is not air"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "frames" / "frame_00000.png"));
}

TEST(CoverageCommand, TheTotalSegmentatorColonIsRefused) {
  SKELNAV_REQUIRE_SHARED_DATA("totalsegmentator-example/masks/colon.nii.gz");
  const fs::path dir = testing::scratch_dir();
  const std::string region = q(testing::shared_data("totalsegmentator-example/ct.nii.gz")) + " --mask " +
                             q(testing::shared_data("totalsegmentator-example/masks/colon.nii.gz")) + " ";
  auto r = testing::run_cli("coverage " + region + "-o " + q(dir / "cov.json"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("inside is not air"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("% of"), std::string::npos) << r.output;  // no "seen" figure printed
  EXPECT_FALSE(fs::exists(dir / "cov.json"));
  r = testing::run_cli("render " + region + "--at-dfs 100 --size 24x24 --no-overlay -o " + q(dir / "f.png"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: the region's inside is not air"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("soft"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace skelnav
