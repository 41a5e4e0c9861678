// `skelnav skeleton`: the whole §2 pipeline through the command line, its outputs,
// its determinism across thread counts, its errors, and real anatomy.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "skelnav/io/image_io.hpp"
#include "skelnav/io/png_io.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// (Built with +=: GCC 12 warns falsely (-Wrestrict, its bug 105329) on "'" + string + "'".)
std::string q(const fs::path& p) {
  std::string s(1, '\'');
  s += p.string();
  s += '\'';
  return s;
}

// A U-shaped tube (two legs and a bend) as a 0/1 mask with anisotropic spacing.
fs::path write_u_tube(const fs::path& dir) {
  Geometry g;
  g.dims = {40, 40, 24};
  g.spacing_mm = {1.0, 1.0, 1.5};
  g.origin_mm = {10, -20, 5};
  MaskVolume mask(g, 0);
  const double r = 4.0;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double x = i, y = j, z = k * 1.5;
        // Legs along y at x = 10 and x = 30 mm (z = 18 mm) from y = 5 to 22 mm, joined
        // by a half circle of radius 10 mm about (20, 22).
        double d = 1e9;
        if (y >= 5 && y <= 22) d = std::min(std::hypot(x - 10, z - 18), std::hypot(x - 30, z - 18));
        if (y > 22) d = std::hypot(std::hypot(x - 20, y - 22) - 10, z - 18);
        if (d < r) mask.at(i, j, k) = 1;
      }
  write_volume(mask, dir / "u.nrrd");
  return dir / "u.nrrd";
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SkeletonCommand, WritesEveryOutputAndASummary) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  const auto r = testing::run_cli("skeleton " + q(mask) + " --mask " + q(mask) + " -o " + q(dir / "u.skel.json") +
                                  " --vtk " + q(dir / "u.vtk") + " --swc " + q(dir / "u.swc") + " --markups " +
                                  q(dir / "u.mrk.json") + " --csv " + q(dir / "u.csv") + " --preview " +
                                  q(dir / "u.png") + " --save-dfb " + q(dir / "dfb.nrrd") + " --save-dfs " +
                                  q(dir / "dfs.nii.gz"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("centerline:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("time (s):"), std::string::npos) << r.output;
  for (const char* f : {"u.skel.json", "u.vtk", "u.swc", "u.mrk.json", "u.csv", "u.png", "dfb.nrrd", "dfs.nii.gz"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const Skeleton s = read_skeleton_json(dir / "u.skel.json");
  // The centerline runs the whole U: two legs of 17 mm and a half circle of 31 mm.
  EXPECT_GT(s.centerline().length_mm(), 55.0);
  EXPECT_EQ(s.paths.size(), 1u) << "a U has no branch";
  const ScalarVolume dfb = read_scan(dir / "dfb.nrrd");
  EXPECT_EQ(dfb.geometry.dims, (Index3{40, 40, 24}));
  EXPECT_NEAR(dfb.geometry.origin_mm.x, 10, 1e-6);
  // The DFB on the centerline is the radius written into the skeleton.
  const Index3 mid = s.centerline().ijk[s.centerline().ijk.size() / 2];
  EXPECT_FLOAT_EQ(dfb.at(mid), static_cast<float>(s.centerline().radius_mm[s.centerline().ijk.size() / 2]));
  // The DFS field holds every voxel's distance from the source: 0 at S, the centerline's at E.
  const ScalarVolume dfs = read_scan(dir / "dfs.nii.gz");
  EXPECT_FLOAT_EQ(dfs.at(s.source_ijk), 0.0f);
  EXPECT_FLOAT_EQ(dfs.at(s.end_ijk), static_cast<float>(s.centerline().dfs_mm.front()));
  EXPECT_FLOAT_EQ(dfs.at(0, 0, 0), -1.0f);
  const PngPixels png = read_png_rgba8(dir / "u.png");
  EXPECT_GT(png.width, 100);
}

TEST(SkeletonCommand, ThickSlicesAndFlatEndsGrowNoStubs) {
  // A straight tube (radius 5 mm, 80 mm long) on 0.7 x 0.7 x 2.5 mm voxels. With its ends on
  // the rims of the flat cuts, the paper's cost grew stubs to them (12 branches); with the ends
  // at the centres of the cuts, no cost does.
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {92, 92, 40};
  g.spacing_mm = {0.7, 0.7, 2.5};
  ScalarVolume mask(g, 0.0f);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double x = 0.7 * i - 32, y = 0.7 * j - 32, z = 2.5 * k;
        if (x * x + y * y <= 25 && z >= 10 && z <= 90) mask.at(i, j, k) = 1;
      }
  write_volume(mask, dir / "tube.nrrd");
  const std::string base = "skeleton " + q(dir / "tube.nrrd") + " --mask " + q(dir / "tube.nrrd");
  for (const std::string cost : {"", " --edge-cost inverse-dfb", " --edge-cost length-over-dfb"}) {
    const auto r = testing::run_cli(base + cost + " --force -o " + q(dir / "b.skel.json"));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("branches: none"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("note: the voxels are"), std::string::npos) << r.output;
    const Skeleton s = read_skeleton_json(dir / "b.skel.json");
    // The axis is x = y = 32 mm: voxel 45.7 (i, j); the cuts are the slices k = 4 and 36.
    for (const Index3& end : {s.source_ijk, s.end_ijk}) {
      EXPECT_NEAR(end[0], 45.7, 1.0) << cost;
      EXPECT_NEAR(end[1], 45.7, 1.0) << cost;
      EXPECT_TRUE(end[2] == 4 || end[2] == 36) << cost << " k " << end[2];
    }
  }
}

TEST(SkeletonCommand, SameOutputForOneAndTwoThreads) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  for (int t : {1, 2}) {
    const auto r = testing::run_cli("skeleton " + q(mask) + " --mask " + q(mask) + " --levels 2 --threads " +
                                    std::to_string(t) + " -q -o " + q(dir / ("t" + std::to_string(t) + ".skel.json")) +
                                    " --save-dfb " + q(dir / ("t" + std::to_string(t) + ".nrrd")));
    ASSERT_EQ(r.exit_status, 0) << r.output;
  }
  const Skeleton a = read_skeleton_json(dir / "t1.skel.json"), b = read_skeleton_json(dir / "t2.skel.json");
  ASSERT_EQ(a.paths.size(), b.paths.size());
  for (size_t i = 0; i < a.paths.size(); ++i) {
    EXPECT_EQ(a.paths[i].ijk, b.paths[i].ijk);
    EXPECT_EQ(a.paths[i].radius_mm, b.paths[i].radius_mm);
    EXPECT_EQ(a.paths[i].dfs_mm, b.paths[i].dfs_mm);
  }
  EXPECT_EQ(slurp(dir / "t1.nrrd"), slurp(dir / "t2.nrrd"));
  // The whole file, byte for byte (no timings, no thread count in it).
  EXPECT_EQ(slurp(dir / "t1.skel.json"), slurp(dir / "t2.skel.json"));
}

TEST(SkeletonCommand, BadInputIsExitTwoWithNoOutput) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  const std::string base = "skeleton " + q(mask) + " --mask " + q(mask) + " ";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases{
      {"--source 0,0,0 -o " + q(dir / "a.skel.json"), "outside the navigable region"},
      {"--source 99,0,0 -o " + q(dir / "a.skel.json"), "outside the volume"},
      {"--source 1,2 -o " + q(dir / "a.skel.json"), "three numbers"},
      {"--source 10,10,12 --end 10,10,12 -o " + q(dir / "a.skel.json"), "same voxel"},
      {"--min-branch-length nan -o " + q(dir / "a.skel.json"), "not a finite number"},
      {"-o " + q(dir / "a.txt"), ".skel.json"},
      {"-o " + q(dir / "nofolder" / "a.skel.json"), "does not exist"},
      {"-o " + q(dir / "a.skel.json") + " --save-dfb " + q(dir / "d.xyz"), ""},
      // Two outputs of one name: the later would replace the earlier (also through ./).
      // Each export's format comes from its option, so a name of another format is refused.
      {"-o " + q(dir / "a.skel.json") + " --vtk " + q(dir / "a.swc"), "ending in .vtk"},
      {"-o " + q(dir / "a.skel.json") + " --swc " + q(dir / "a.vtk"), "ending in .swc"},
      {"-o " + q(dir / "a.skel.json") + " --markups " + q(dir / "a.json"), "ending in .mrk.json"},
      {"-o " + q(dir / "a.skel.json") + " --csv " + q(dir / "a.txt"), "ending in .csv"},
      // An automatic source side with a given source would be ignored.
      {"-o " + q(dir / "a.skel.json") + " --source 1,1,1 --source-side lowest-slice", "drop one of them"},
      // Options of other region modes would be ignored.
      {"-o " + q(dir / "a.skel.json") + " --keep-holes", "--keep-holes is for"},
      {"-o " + q(dir / "a.skel.json") + " --min-component-voxels 5", "--min-component-voxels is for"},
      {"-o " + q(dir / "a.skel.json") + " --save-dfb " + q(dir / "d.nrrd") + " --save-dfs " + q(dir / "." / "d.nrrd"),
       "same file"},
  };
  for (const Case& c : cases) {
    const auto r = testing::run_cli(base + c.args);
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "a.skel.json")) << c.args;
    EXPECT_FALSE(fs::exists(dir / "d.nrrd")) << c.args;
  }
  const auto missing = testing::run_cli("skeleton " + q(dir / "nothing.nrrd") + " --mask " + q(mask) + " -o " +
                                        q(dir / "a.skel.json"));
  EXPECT_EQ(missing.exit_status, 2) << missing.output;
}

// A rib cage's upper ribs hang off the spine above the centerline's exit: branches of
// branches, which the default single level leaves out. The summary says that more levels
// would find more, and stops saying so once --levels reaches the tree's depth.
TEST(SkeletonCommand, SaysWhenMoreLevelsWouldFindMoreBranches) {
  const fs::path dir = testing::scratch_dir();
  auto r = testing::run_cli("phantom ribcage --scale 0.25 -q -o " + q(dir / "rc.nrrd") + " --mask " +
                            q(dir / "rc_mask.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const std::string base = "skeleton " + q(dir / "rc.nrrd") + " --mask " + q(dir / "rc_mask.nrrd") +
                           " --source-side lowest-slice";
  // A level limit that stops short of the tree's last level gets the note; the default (every
  // level) does not need one.
  r = testing::run_cli(base + " --levels 1 -o " + q(dir / "one.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("note: --levels 2 would find"), std::string::npos) << r.output;
  r = testing::run_cli(base + " -o " + q(dir / "all.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("would find"), std::string::npos) << r.output;
  EXPECT_GT(read_skeleton_json(dir / "all.skel.json").paths.size(), read_skeleton_json(dir / "one.skel.json").paths.size());
}

// The tree phantom with 2 levels has 3 branches. Before candidates were taken longest first, a
// short side sub-tree rooted beside a long one at the carina (the tree's parallel chains in a
// wide tube) was kept as a branch of its own, side by side with the real one: 5 branches.
TEST(SkeletonCommand, TreePhantomHasNoBranchesSideBySide) {
  const fs::path dir = testing::scratch_dir();
  auto r = testing::run_cli("phantom tree --levels 2 --scale 0.5 -q -o " + q(dir / "t.nrrd") + " --mask " +
                            q(dir / "t_mask.nrrd"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli("skeleton " + q(dir / "t.nrrd") + " --mask " + q(dir / "t_mask.nrrd") +
                       " --source-side highest-slice --levels 2 -q -o " + q(dir / "t.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Skeleton s = read_skeleton_json(dir / "t.skel.json");
  EXPECT_EQ(s.branch_count(1), 2);
  EXPECT_EQ(s.paths.size(), 4u) << "the centerline and the truth's 3 branches";
}

// With --mask the region comes from the mask: of INPUT only the grid is read (its header), so
// a scan whose voxel data is cut short gives the same skeleton, while a threshold, which needs
// its values, refuses it.
TEST(SkeletonCommand, AMaskNeedsOnlyTheScansGrid) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  ScalarVolume scan = read_scan(mask);
  for (float& v : scan.voxels) v = v > 0 ? -1000.0f : 40.0f;
  write_volume(scan, dir / "ct.nrrd", {.compress = false});
  const auto whole = testing::run_cli("skeleton " + q(dir / "ct.nrrd") + " --mask " + q(mask) + " -o " + q(dir / "a.skel.json"));
  ASSERT_EQ(whole.exit_status, 0) << whole.output;
  fs::resize_file(dir / "ct.nrrd", fs::file_size(dir / "ct.nrrd") - 4000);  // a cut-off copy
  const auto cut = testing::run_cli("skeleton " + q(dir / "ct.nrrd") + " --mask " + q(mask) + " -o " + q(dir / "b.skel.json"));
  ASSERT_EQ(cut.exit_status, 0) << cut.output;
  EXPECT_EQ(slurp(dir / "a.skel.json"), slurp(dir / "b.skel.json"));
  const auto threshold = testing::run_cli("skeleton " + q(dir / "ct.nrrd") + " --threshold=-1100:-900 --seed 10,10,12 -o " +
                                          q(dir / "c.skel.json"));
  EXPECT_EQ(threshold.exit_status, 2) << threshold.output;
  EXPECT_FALSE(fs::exists(dir / "c.skel.json"));
}

TEST(SkeletonCommand, AMaskWithoutAFileIsTheInputItself) {
  // `skeleton m.nrrd --mask` is `skeleton m.nrrd --mask m.nrrd`: the same skeleton, byte for byte.
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  const auto twice = testing::run_cli("skeleton " + q(mask) + " --mask " + q(mask) + " -o " + q(dir / "a.skel.json"));
  ASSERT_EQ(twice.exit_status, 0) << twice.output;
  const auto once = testing::run_cli("skeleton " + q(mask) + " --mask -o " + q(dir / "b.skel.json"));
  ASSERT_EQ(once.exit_status, 0) << once.output;
  EXPECT_EQ(slurp(dir / "a.skel.json"), slurp(dir / "b.skel.json"));
  const auto last = testing::run_cli("skeleton " + q(mask) + " -o " + q(dir / "c.skel.json") + " --mask");
  ASSERT_EQ(last.exit_status, 0) << last.output;
  EXPECT_EQ(slurp(dir / "a.skel.json"), slurp(dir / "c.skel.json"));
  // --label still applies to it.
  const auto label = testing::run_cli("skeleton " + q(mask) + " --mask --label 1 -o " + q(dir / "d.skel.json"));
  EXPECT_EQ(label.exit_status, 0) << label.output;
  const auto absent = testing::run_cli("skeleton " + q(mask) + " --mask --label 7 -o " + q(dir / "e.skel.json"));
  EXPECT_EQ(absent.exit_status, 2) << absent.output;
  EXPECT_NE(absent.output.find("label 7 is not present in mask u.nrrd"), std::string::npos) << absent.output;
  EXPECT_FALSE(fs::exists(dir / "e.skel.json"));
}

// The skeleton file without its options (which name the input's path).
nlohmann::json without_paths(const fs::path& skel) {
  nlohmann::json j = nlohmann::json::parse(slurp(skel));
  j.erase("options");
  return j;
}

// A mask is read slab by slab as it is decoded: every format, and slabs of 1 slice, 7 slices
// or the whole scan (SKELNAV_SLAB_SLICES), give the skeleton of the whole-volume read.
TEST(SkeletonCommand, AMaskReadInSlabsGivesTheSameSkeletonInEveryFormat) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  const MaskVolume m = [&] {
    const ScalarVolume v = read_scan(mask);
    MaskVolume out(v.geometry, 0);
    for (size_t i = 0; i < v.voxels.size(); ++i) out.voxels[i] = v.voxels[i] != 0;
    return out;
  }();
  // The reference: the whole scan as one slab, from the file write_u_tube wrote.
  ::setenv("SKELNAV_SLAB_SLICES", "100000", 1);
  auto r = testing::run_cli("skeleton " + q(mask) + " --mask -o " + q(dir / "ref.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const nlohmann::json want = without_paths(dir / "ref.skel.json");
  int n = 0;
  for (const std::string ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"})
    for (const bool compress : {false, true}) {
      if ((ext == ".nii" || ext == ".nii.gz") && !compress) continue;  // (the extension decides)
      const fs::path file = dir / ("m" + std::to_string(n++) + ext);
      write_volume(m, file, {.compress = compress});
      for (const char* slab : {"1", "7", "100000"}) {
        ::setenv("SKELNAV_SLAB_SLICES", slab, 1);
        const fs::path out = dir / ("s" + std::to_string(n) + "-" + slab + ".skel.json");
        r = testing::run_cli("skeleton " + q(file) + " --mask -o " + q(out));
        ASSERT_EQ(r.exit_status, 0) << file << " " << slab << ": " << r.output;
        EXPECT_EQ(without_paths(out), want) << file << ", slabs of " << slab;
      }
    }
  ::unsetenv("SKELNAV_SLAB_SLICES");
}

// --auto-lumen and --threshold are built slab by slab as the scan is read too: the same
// skeleton for any slab size, the mask's (the region is the same tube), and a scan with a NaN
// voxel (read as its lowest value, which only the whole scan tells) segmented whole instead.
TEST(SkeletonCommand, AWindowOrAirRegionReadInSlabsGivesTheMasksSkeleton) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  ScalarVolume scan = read_scan(mask);
  for (float& v : scan.voxels) v = v > 0 ? -1000.0f : 40.0f;
  write_volume(scan, dir / "ct.nii.gz");
  scan.voxels[0] = std::numeric_limits<float>::quiet_NaN();  // a border voxel: dropped with the outside air
  write_volume(scan, dir / "nan.nrrd");
  auto r = testing::run_cli("skeleton " + q(mask) + " --mask -o " + q(dir / "ref.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const nlohmann::json want = without_paths(dir / "ref.skel.json");
  int n = 0;
  for (const char* slab : {"1", "7", "100000"}) {
    ::setenv("SKELNAV_SLAB_SLICES", slab, 1);
    for (const std::string mode : {"--auto-lumen", "--threshold=-1100:-900 --seed 10,10,12"}) {
      const fs::path out = dir / ("s" + std::to_string(n++) + ".skel.json");
      r = testing::run_cli("skeleton " + q(dir / "ct.nii.gz") + " " + mode + " -o " + q(out));
      ASSERT_EQ(r.exit_status, 0) << mode << " " << slab << ": " << r.output;
      EXPECT_EQ(without_paths(out)["paths"], want["paths"]) << mode << ", slabs of " << slab;
    }
    const fs::path out = dir / ("nan" + std::to_string(n++) + ".skel.json");
    r = testing::run_cli("skeleton " + q(dir / "nan.nrrd") + " --auto-lumen -o " + q(out));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_NE(r.output.find("1 voxel of the scan is NaN or infinite; read as its lowest value, -1000"),
              std::string::npos) << r.output;
    EXPECT_EQ(without_paths(out)["paths"], want["paths"]) << "NaN, slabs of " << slab;
  }
  ::unsetenv("SKELNAV_SLAB_SLICES");
}

// A cut-off mask is refused as before, whatever the slab size: exit 2, the reader's message, no output.
TEST(SkeletonCommand, ATruncatedMaskIsRefusedWithNoOutput) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  const ScalarVolume v = read_scan(mask);
  for (const std::string name : {"m.nii.gz", "m.nrrd", "m.nii"}) {
    write_volume(v, dir / name);
    fs::resize_file(dir / name, fs::file_size(dir / name) - 9);
    std::string want;
    try {
      read_scan(dir / name);
    } catch (const std::exception& e) {
      want = e.what();
    }
    ASSERT_FALSE(want.empty()) << name;
    for (const char* slab : {"1", "7", "100000"}) {
      ::setenv("SKELNAV_SLAB_SLICES", slab, 1);
      const auto r = testing::run_cli("skeleton " + q(dir / name) + " --mask -o " + q(dir / "x.skel.json"));
      EXPECT_EQ(r.exit_status, 2) << name << " " << slab << ": " << r.output;
      EXPECT_NE(r.output.find(want), std::string::npos) << name << " " << slab << ": " << r.output;
      EXPECT_FALSE(fs::exists(dir / "x.skel.json"));
    }
    ::unsetenv("SKELNAV_SLAB_SLICES");
  }
}

TEST(SkeletonCommand, ExistingOutputIsKeptUnlessForced) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  std::ofstream(dir / "mine.skel.json") << "precious";
  const std::string cmd = "skeleton " + q(mask) + " --mask " + q(mask) + " -q -o " + q(dir / "mine.skel.json");
  const auto refused = testing::run_cli(cmd);
  EXPECT_EQ(refused.exit_status, 2);
  EXPECT_NE(refused.output.find("--force"), std::string::npos) << refused.output;
  EXPECT_EQ(slurp(dir / "mine.skel.json"), "precious");
  EXPECT_EQ(testing::run_cli(cmd + " --force").exit_status, 0);
  EXPECT_NO_THROW(read_skeleton_json(dir / "mine.skel.json"));
}

TEST(SkeletonCommand, ForceNeverOverwritesAnInput) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  ScalarVolume scan = read_scan(mask);
  for (float& v : scan.voxels) v = v > 0 ? -1000.0f : 40.0f;
  write_volume(scan, dir / "ct.nrrd");
  const std::string before_scan = slurp(dir / "ct.nrrd"), before_mask = slurp(mask);
  const std::string run = "skeleton " + q(dir / "ct.nrrd") + " --mask " + q(mask) + " -q --force -o " + q(dir / "s.skel.json");
  // The scan, the mask (also by another spelling of its path) and, for render, the skeleton read.
  for (const std::string& clobber : {" --save-dfb " + q(dir / "ct.nrrd"), " --save-dfs " + q(dir / "." / "u.nrrd")}) {
    const auto r = testing::run_cli(run + clobber);
    EXPECT_EQ(r.exit_status, 2) << clobber;
    EXPECT_NE(r.output.find("is also an input of this run"), std::string::npos) << r.output;
  }
  EXPECT_EQ(slurp(dir / "ct.nrrd"), before_scan);
  EXPECT_EQ(slurp(mask), before_mask);
  EXPECT_FALSE(fs::exists(dir / "s.skel.json"));
  ASSERT_EQ(testing::run_cli(run).exit_status, 0);
  // (A skeleton file is read by its content, so one named like the frame is a skeleton too.)
  fs::copy_file(dir / "s.skel.json", dir / "frame.png");
  const std::string skeleton = slurp(dir / "frame.png");
  const auto render = testing::run_cli("render " + q(dir / "ct.nrrd") + " --mask " + q(mask) + " --skeleton " +
                                       q(dir / "frame.png") + " --at-dfs 5 --size 32x32 --force -o " +
                                       q(dir / "frame.png"));
  EXPECT_EQ(render.exit_status, 2) << render.output;
  EXPECT_NE(render.output.find("is also an input of this run"), std::string::npos) << render.output;
  EXPECT_EQ(slurp(dir / "frame.png"), skeleton);
}

// A bad --skeleton file is found before the scan is read (and the distance field computed):
// with a scan that could not be read at all, the error is still about the skeleton.
TEST(SkeletonCommand, ABadSkeletonFileFailsBeforeTheScanIsRead) {
  const fs::path dir = testing::scratch_dir();
  std::ofstream(dir / "bad.skel.json") << "{\"format\": \"skelnav-skeleton\", \"version\": 1, \"paths\": []}";
  std::ofstream(dir / "ct.nrrd") << "not a scan";
  for (const std::string command : {"render", "flythrough", "coverage"}) {
    std::string args = command + " " + q(dir / "ct.nrrd") + " --threshold=-1100:-900 --seed 1,1,1 --skeleton " +
                       q(dir / "bad.skel.json");
    args += command == "render" ? " --at-dfs 5 -o " + q(dir / "f.png") : command == "flythrough" ? " -o " + q(dir / "frames") : "";
    const auto r = testing::run_cli(args);
    EXPECT_EQ(r.exit_status, 2) << command << ": " << r.output;
    EXPECT_NE(r.output.find("bad.skel.json"), std::string::npos) << command << ": " << r.output;
    EXPECT_EQ(r.output.find("ct.nrrd"), std::string::npos) << command << ": " << r.output;
  }
}

TEST(SkeletonCommand, NavigationCommandsRefuseASkeletonOfAnotherGrid) {
  const fs::path dir = testing::scratch_dir();
  const fs::path mask = write_u_tube(dir);
  ASSERT_EQ(testing::run_cli("skeleton " + q(mask) + " --mask " + q(mask) + " -q -o " + q(dir / "u.skel.json")).exit_status, 0);
  // The same tube on a grid shifted by one voxel.
  ScalarVolume other = read_scan(mask);
  other.geometry.origin_mm.x += 1.0;
  write_volume(other, dir / "other.nrrd");
  const std::string common = q(dir / "other.nrrd") + " --mask " + q(dir / "other.nrrd") + " --skeleton " + q(dir / "u.skel.json");
  for (const std::string& cmd : {"render " + common + " --at-dfs 10 -o " + q(dir / "f.png"),
                                 "flythrough " + common + " -o " + q(dir / "frames"),
                                 "coverage " + common + " -o " + q(dir / "c.json")}) {
    const auto r = testing::run_cli(cmd);
    EXPECT_EQ(r.exit_status, 2) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("another grid"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir / "f.png"));
  EXPECT_FALSE(fs::exists(dir / "c.json"));
}

TEST(SkeletonCommand, ColonOfTheTotalSegmentatorExample) {
  SKELNAV_REQUIRE_SHARED_DATA("totalsegmentator-example/masks/colon.nii.gz");
  const fs::path dir = testing::scratch_dir();
  const fs::path ct = testing::shared_data("totalsegmentator-example/ct.nii.gz");
  const fs::path colon = testing::shared_data("totalsegmentator-example/masks/colon.nii.gz");
  const auto r = testing::run_cli("skeleton " + q(ct) + " --mask " + q(colon) + " -o " + q(dir / "c.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("3 components"), std::string::npos) << r.output;
  const Skeleton s = read_skeleton_json(dir / "c.skel.json");
  EXPECT_EQ(s.region_voxels, 54115);
  // A colon segment of half a metre or more, radius plausible for a colon (3 mm voxels).
  EXPECT_GT(s.centerline().length_mm(), 400.0);
  for (double radius : s.centerline().radius_mm) {
    EXPECT_GE(radius, 3.0);
    EXPECT_LE(radius, 40.0);
  }
  // --all-components: one skeleton per component, largest first; a --source cannot serve them all.
  const std::string all = "skeleton " + q(ct) + " --mask " + q(colon) + " --all-components -q ";
  ASSERT_EQ(testing::run_cli(all + "-o " + q(dir / "all.skel.json")).exit_status, 0);
  EXPECT_EQ(read_skeleton_json(dir / "all.skel.json").region_voxels, 54115);
  EXPECT_EQ(read_skeleton_json(dir / "all.c2.skel.json").region_voxels, 2697);
  EXPECT_EQ(read_skeleton_json(dir / "all.c3.skel.json").region_voxels, 1076);
  const auto refused = testing::run_cli(all + "--source 50,60,90 -o " + q(dir / "one.skel.json"));
  EXPECT_EQ(refused.exit_status, 2) << refused.output;
  EXPECT_FALSE(fs::exists(dir / "one.skel.json"));
}

TEST(SkeletonCommand, AirwayTreeOfTheChestCt) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const fs::path dir = testing::scratch_dir();
  const fs::path ct = testing::shared_data("lidc-idri-0314-chest-ct/dicom");
  const auto r = testing::run_cli("skeleton " + q(ct) + " --threshold=-1024:-950 --seed 240,236,260 " +
                                  "--source-side highest-slice -o " + q(dir / "a.skel.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Skeleton s = read_skeleton_json(dir / "a.skel.json");
  // The source is on the top slice, where the trachea leaves the scan; the centerline
  // comes down the trachea (radius several mm) and the tree has branches.
  EXPECT_EQ(s.source_ijk[2], 274);
  const auto& radius = s.centerline().radius_mm;
  // (Within 40 mm of the top slice the scan's border caps the DFB; noise specks left as
  // holes would cap it near 2 mm.)
  EXPECT_GT(*std::max_element(radius.end() - 40, radius.end()), 3.5) << "trachea radius near the source";
  EXPECT_GT(*std::max_element(radius.begin(), radius.end()), 5.5) << "trachea radius";
  EXPECT_GT(s.centerline().length_mm(), 150.0);
  EXPECT_GE(s.branch_count(1), 4);
  EXPECT_LE(s.branch_count(1), 60);
}

}  // namespace
}  // namespace skelnav
