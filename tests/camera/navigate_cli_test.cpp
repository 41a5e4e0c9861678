// `skelnav navigate` end to end on a torus-arc tube written as a mask: skeleton, then a
// fly-through and a script replay; identical bytes for any thread count; bad input exits 2
// with a message and leaves no output file; existing outputs need --force.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "camera_fixtures.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string quoted(const fs::path& p) {
  std::string q(1, '\'');   // (built up, not "'" + s: GCC 12 warns falsely on that)
  q += p.string();
  q += '\'';
  return q;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(NavigateCommand, FlyThroughAndScriptOnATubeMask) {
  const fs::path dir = testing::scratch_dir();
  auto w = camtest::torus_tube();
  const fs::path mask = dir / "tube.nii.gz";
  write_volume(w->region.to_scan_mask(), mask);
  const std::string region = quoted(mask) + " --mask " + quoted(mask);
  auto r = testing::run_cli("skeleton " + region + " -o " + quoted(dir / "tube.skel.json") + " --quiet");
  ASSERT_EQ(r.exit_status, 0) << r.output;

  const std::string base = "navigate " + region + " --skeleton " + quoted(dir / "tube.skel.json");
  r = testing::run_cli(base + " --auto --threads 1 -o " + quoted(dir / "auto1.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli(base + " --auto --threads 2 -o " + quoted(dir / "auto2.json") + " --quiet");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(slurp(dir / "auto1.json"), slurp(dir / "auto2.json"));
  const auto poses = nlohmann::json::parse(slurp(dir / "auto1.json"));
  EXPECT_EQ(poses["format"], "skelnav-camera-poses");
  ASSERT_GT(poses["frames"].size(), 10u);
  for (const auto& f : poses["frames"]) {
    EXPECT_EQ(f["mode"], "automatic");
    EXPECT_GT(f["dfb_mm"].get<double>(), 0.0);
  }
  // The flight ends near the other end of the tube: DFS small there.
  const auto& last = poses["frames"].back();
  EXPECT_LT(last["dfs_mm"].get<double>(), poses["frames"][0]["dfs_mm"].get<double>());

  {
    std::ofstream s(dir / "script.json");
    s << R"({"duration_s": 3, "events": [{"t_s": 0, "event": "forward_down"},
            {"t_s": 0.5, "event": "cursor", "x": 0.4, "y": 0}, {"t_s": 1.5, "event": "toggle_automatic"}]})";
  }
  r = testing::run_cli(base + " --script " + quoted(dir / "script.json") + " --fps 10 -o " + quoted(dir / "s.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const auto scripted = nlohmann::json::parse(slurp(dir / "s.json"));
  EXPECT_EQ(scripted["frames"].size(), 31u);
  EXPECT_EQ(scripted["frames"][30]["mode"], "automatic");

  // Existing output without --force: exit 2, file untouched.
  const std::string before = slurp(dir / "s.json");
  r = testing::run_cli(base + " --script " + quoted(dir / "script.json") + " -o " + quoted(dir / "s.json"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_EQ(slurp(dir / "s.json"), before);

  // Bad input: exit 2, a message, no output.
  {
    std::ofstream s(dir / "bad.json");
    s << R"({"events": [{"t_s": 1, "event": "jump"}]})";
  }
  r = testing::run_cli(base + " --script " + quoted(dir / "bad.json") + " -o " + quoted(dir / "bad_out.json"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.output.find("unknown event"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad_out.json"));
  r = testing::run_cli(base + " --auto --script " + quoted(dir / "script.json") + " -o " + quoted(dir / "x.json"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.output.find("exactly one of"), std::string::npos) << r.output;
  r = testing::run_cli(base + " --auto --path 7 -o " + quoted(dir / "x.json"));
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_NE(r.output.find("--path 7"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.json"));
  // A skeleton's name for the poses: refused, saying why (".skel.json" also ends in ".json").
  r = testing::run_cli(base + " --auto -o " + quoted(dir / "x.skel.json"));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("not in .skel.json"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.skel.json"));
  // More frames than a poses file may hold: refused before the simulation (it used to fill
  // the memory, then fail with exit status 1 and a wrong hint about the region's size).
  for (const char* args : {" --auto --duration 1e7", " --auto --fps 1e6"}) {
    r = testing::run_cli(base + args + " -o " + quoted(dir / "x.json"));
    EXPECT_EQ(r.exit_status, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find("lower --fps or --duration"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "x.json"));
  }
  // NaN is refused (it used to leave the default in place), and --speed over a --params file's
  // own speed says which one is used.
  for (const char* args : {" --auto --speed nan", " --auto --duration nan"}) {
    r = testing::run_cli(base + args + " -o " + quoted(dir / "x.json"));
    EXPECT_EQ(r.exit_status, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find("not a finite number"), std::string::npos) << r.output;
  }
  std::ofstream(dir / "fast.json") << R"({"fly_speed_mm_s": 40})";
  r = testing::run_cli(base + " --auto --params " + quoted(dir / "fast.json") + " --speed 10 -q -o " +
                       quoted(dir / "p.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("--speed 10 mm/s replaces fly_speed_mm_s 40"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace skelnav
