// --airway (region_options.hpp, segment/airway_region.hpp) through the command line: a
// generated airway tube in noisy parenchyma, the chosen window in the report and the
// skeleton file, every bad seed (exit 2, a message, no file), and the chest CT's trachea:
// no false branch inside it and a radius near its lumen's (against --threshold=-1024:-950).

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "skelnav/core/vec3.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) { return testing::shell_quoted(p); }
bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A tube of noisy air (-960 +-40 HU) along z through noisy parenchyma (-850 +-40 HU), in soft
// tissue (40 HU) at the in-plane border.
fs::path write_tube_scan(const fs::path& dir) {
  Geometry g;
  g.dims = {32, 32, 24};
  g.spacing_mm = {0.8, 0.8, 1.0};
  ScalarVolume s(g, 40.0f);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 2; j < g.dims[1] - 2; ++j)
      for (int64_t i = 2; i < g.dims[0] - 2; ++i) {
        const int64_t l = g.linear_index(i, j, k);
        const double r2 = (i - 16.0) * (i - 16.0) + (j - 16.0) * (j - 16.0);
        const float n = static_cast<float>((l * 7919 + 13) % 81 - 40);  // -40..40, a fixed pattern
        s.voxels[static_cast<size_t>(l)] = (r2 <= 25 ? -960.0f : -850.0f) + n;
      }
  const fs::path p = dir / "tube.nii.gz";
  write_volume(s, p);
  return p;
}

TEST(AirwayCommand, ReportsTheChosenWindow) {
  const fs::path dir = testing::scratch_dir();
  const fs::path scan = write_tube_scan(dir);
  const auto r = testing::run_cli("region " + q(scan) + " --airway --seed 16,16,12 -o " + q(dir / "m.nrrd") +
                                  " --json " + q(dir / "r.json"));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "airway window -1024:")) << r.output;
  EXPECT_TRUE(contains(r.output, "(6-connected)")) << r.output;
  EXPECT_TRUE(contains(r.output, "a leak")) << r.output;
  std::ifstream f(dir / "r.json");
  const nlohmann::json j = nlohmann::json::parse(f);
  EXPECT_EQ(j["mode"], "airway");
  EXPECT_EQ(j["options"]["airway"], true);
  EXPECT_EQ(j["options"]["connectivity"], 6);
  const std::string window = j["options"]["airway_window"];
  EXPECT_EQ(window.rfind("-1024:", 0), 0u) << window;
  // The tube: 81 voxels a slice (radius 5) x 24 slices, nothing of the parenchyma.
  EXPECT_EQ(j["region_voxels"], 81 * 24) << r.output;
  // --seed-mm: the same voxel (16,16,12) as a point in mm gives the same region.
  const auto mm = testing::run_cli("region " + q(scan) + " --airway --seed-mm 12.8,12.8,12 --json " + q(dir / "mm.json"));
  ASSERT_EQ(mm.exit_status, 0) << mm.output;
  std::ifstream fm(dir / "mm.json");
  const nlohmann::json jm = nlohmann::json::parse(fm);
  EXPECT_EQ(jm["region_voxels"], j["region_voxels"]);
  EXPECT_EQ(jm["options"]["airway_window"], window);
  // The skeleton file says how its region was made, window included.
  const auto s = testing::run_cli("skeleton " + q(scan) + " --airway --seed 16,16,12 -q -o " + q(dir / "t.skel.json"));
  ASSERT_EQ(s.exit_status, 0) << s.output;
  const Skeleton skel = read_skeleton_json(dir / "t.skel.json");
  const nlohmann::json region = nlohmann::json::parse(skel.options.at("region"));
  EXPECT_EQ(region["airway"], true);
  EXPECT_EQ(region["airway_window"], window);
  EXPECT_EQ(region["seed"], "16,16,12");
}

TEST(AirwayCommand, BadSeedsAreInputErrors) {
  const fs::path dir = testing::scratch_dir();
  const fs::path scan = write_tube_scan(dir);
  struct Case {
    std::string name, args, expected;
  };
  const Case cases[] = {
      {"seed in tissue", " --airway --seed 0,0,3", "not in air"},
      {"seed outside", " --airway --seed 16,16,40", "outside the volume"},
      {"seed-mm outside", " --airway --seed-mm 500,0,0", "outside the volume"},
      {"no seed", " --airway", "--airway needs a seed"},
      {"two seeds", " --airway --seed 16,16,12 --seed-mm 0,0,0", "not both"},
      {"with a window", " --airway --threshold=-1024:-900 --seed 16,16,12", "several region modes"},
  };
  for (const Case& c : cases) {
    const auto r = testing::run_cli("region " + q(scan) + c.args + " -o " + q(dir / "m.nrrd"));
    EXPECT_EQ(r.exit_status, 2) << c.name << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.expected)) << c.name << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir / "m.nrrd")) << c.name;
  }
  const auto tissue = testing::run_cli("region " + q(scan) + " --airway --seed 0,0,3");
  EXPECT_TRUE(contains(tissue.output, "40 HU")) << tissue.output;
}

// The components of the region's axial slice k (4-connected pixel counts, largest first).
std::vector<int64_t> slice_areas(const ScalarVolume& m, int64_t k) {
  const int64_t nx = m.geometry.dims[0], ny = m.geometry.dims[1];
  std::vector<uint8_t> seen(static_cast<size_t>(nx * ny), 0);
  std::vector<int64_t> areas;
  for (int64_t start = 0; start < nx * ny; ++start) {
    if (seen[static_cast<size_t>(start)] || m.at(start % nx, start / nx, k) == 0) continue;
    std::vector<int64_t> stack{start};
    seen[static_cast<size_t>(start)] = 1;
    int64_t n = 0;
    while (!stack.empty()) {
      const int64_t p = stack.back();
      stack.pop_back();
      ++n;
      const int64_t i = p % nx, j = p / nx;
      const int64_t next[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& c : next) {
        if (c[0] < 0 || c[1] < 0 || c[0] >= nx || c[1] >= ny) continue;
        const int64_t r = c[0] + nx * c[1];
        if (seen[static_cast<size_t>(r)] || m.at(c[0], c[1], k) == 0) continue;
        seen[static_cast<size_t>(r)] = 1;
        stack.push_back(r);
      }
    }
    areas.push_back(n);
  }
  std::sort(areas.rbegin(), areas.rend());
  return areas;
}

// The lumen on planes perpendicular to the trachea's axis (its axial slices are oblique: it
// tilts about 43 degrees from the slice normal). The axis: a least-squares line through the
// centroids (mm) of the largest component of axial slices lo..hi. Each plane through the axis
// at slice k is sampled every 0.25 mm (nearest voxel); the component holding the sample
// nearest the axis gives the equivalent radius sqrt(area / pi) and the inscribed radius (the
// largest distance from one of its samples to a sample outside it).
struct Lumen {
  double tilt_deg = 0;
  double max_equivalent_mm = 0, median_equivalent_mm = 0, max_inscribed_mm = 0;
};

Lumen perpendicular_lumen(const ScalarVolume& m, int64_t lo, int64_t hi) {
  const int64_t nx = m.geometry.dims[0], ny = m.geometry.dims[1], nz = m.geometry.dims[2];
  const double sx = m.geometry.spacing_mm.x, sy = m.geometry.spacing_mm.y, sz = m.geometry.spacing_mm.z;
  std::vector<std::array<double, 3>> centres;  // (z, x, y) mm
  for (int64_t k = lo; k <= hi; ++k) {
    // The largest 4-connected component's centroid (slice_areas counts; here its pixels).
    std::vector<int64_t> label(static_cast<size_t>(nx * ny), 0), best;
    for (int64_t start = 0; start < nx * ny; ++start) {
      if (label[static_cast<size_t>(start)] || m.at(start % nx, start / nx, k) == 0) continue;
      std::vector<int64_t> comp, stack{start};
      label[static_cast<size_t>(start)] = 1;
      while (!stack.empty()) {
        const int64_t p = stack.back();
        stack.pop_back();
        comp.push_back(p);
        const int64_t i = p % nx, j = p / nx;
        const int64_t next[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
        for (const auto& c : next) {
          if (c[0] < 0 || c[1] < 0 || c[0] >= nx || c[1] >= ny) continue;
          const int64_t r = c[0] + nx * c[1];
          if (label[static_cast<size_t>(r)] || m.at(c[0], c[1], k) == 0) continue;
          label[static_cast<size_t>(r)] = 1;
          stack.push_back(r);
        }
      }
      if (comp.size() > best.size()) best = std::move(comp);
    }
    double x = 0, y = 0;
    for (int64_t p : best) x += static_cast<double>(p % nx) * sx, y += static_cast<double>(p / nx) * sy;
    centres.push_back({static_cast<double>(k) * sz, x / static_cast<double>(best.size()), y / static_cast<double>(best.size())});
  }
  double mz = 0, mx = 0, my = 0;
  for (const auto& c : centres) mz += c[0], mx += c[1], my += c[2];
  const double n = static_cast<double>(centres.size());
  mz /= n, mx /= n, my /= n;
  double szz = 0, szx = 0, szy = 0;
  for (const auto& c : centres) szz += (c[0] - mz) * (c[0] - mz), szx += (c[0] - mz) * (c[1] - mx), szy += (c[0] - mz) * (c[2] - my);
  const Vec3 d = normalized(Vec3{szx / szz, szy / szz, 1.0});
  const Vec3 u = normalized(cross(d, Vec3{1, 0, 0}));
  const Vec3 v = cross(d, u);
  Lumen lumen;
  lumen.tilt_deg = std::acos(d.z) * 180 / M_PI;
  constexpr double h = 0.25;
  constexpr int R = 64;  // +-16 mm
  std::vector<double> equivalent;
  for (int64_t k = lo + 4; k <= hi - 4; k += 2) {
    const double z = static_cast<double>(k) * sz;
    const Vec3 c{mx + szx / szz * (z - mz), my + szy / szz * (z - mz), z};
    const int W = 2 * R + 1;
    std::vector<uint8_t> in(static_cast<size_t>(W * W), 0);
    for (int b = 0; b < W; ++b)
      for (int a = 0; a < W; ++a) {
        const Vec3 p = c + (a - R) * h * u + (b - R) * h * v;
        const int64_t i = std::llround(p.x / sx), j = std::llround(p.y / sy), kk = std::llround(p.z / sz);
        in[static_cast<size_t>(a + W * b)] =
            i >= 0 && j >= 0 && kk >= 0 && i < nx && j < ny && kk < nz && m.at(i, j, kk) != 0;
      }
    int start = -1;
    double nearest = 1e30;
    for (int q = 0; q < W * W; ++q) {
      const double r2 = double((q % W - R) * (q % W - R) + (q / W - R) * (q / W - R));
      if (in[static_cast<size_t>(q)] && r2 < nearest) nearest = r2, start = q;
    }
    if (start < 0) continue;
    std::vector<uint8_t> comp(in.size(), 0);
    std::vector<int> stack{start}, members;
    comp[static_cast<size_t>(start)] = 1;
    while (!stack.empty()) {
      const int q = stack.back();
      stack.pop_back();
      members.push_back(q);
      const int a = q % W, b = q / W;
      const int next[4][2] = {{a - 1, b}, {a + 1, b}, {a, b - 1}, {a, b + 1}};
      for (const auto& e : next) {
        if (e[0] < 0 || e[1] < 0 || e[0] >= W || e[1] >= W) continue;
        const int r = e[0] + W * e[1];
        if (!in[static_cast<size_t>(r)] || comp[static_cast<size_t>(r)]) continue;
        comp[static_cast<size_t>(r)] = 1;
        stack.push_back(r);
      }
    }
    std::vector<int> rim;
    for (int q = 0; q < W * W; ++q) {
      if (comp[static_cast<size_t>(q)]) continue;
      const int a = q % W, b = q / W;
      const int next[4][2] = {{a - 1, b}, {a + 1, b}, {a, b - 1}, {a, b + 1}};
      for (const auto& e : next)
        if (e[0] >= 0 && e[1] >= 0 && e[0] < W && e[1] < W && comp[static_cast<size_t>(e[0] + W * e[1])]) {
          rim.push_back(q);
          break;
        }
    }
    double inscribed2 = 0;
    for (const int q : members) {
      double d2 = 1e30;
      for (const int r : rim) {
        const double da = q % W - r % W, db = q / W - r / W;
        d2 = std::min(d2, da * da + db * db);
      }
      inscribed2 = std::max(inscribed2, d2);
    }
    equivalent.push_back(std::sqrt(static_cast<double>(members.size()) * h * h / M_PI));
    lumen.max_inscribed_mm = std::max(lumen.max_inscribed_mm, std::sqrt(inscribed2) * h);
  }
  std::sort(equivalent.begin(), equivalent.end());
  lumen.max_equivalent_mm = equivalent.back();
  lumen.median_equivalent_mm = equivalent[equivalent.size() / 2];
  return lumen;
}

struct TracheaReport {
  int64_t carina_k = -1;          // the highest slice where the trachea's cross-section is two bronchi
  int64_t bronchus_k = -1;        // the highest slice (off the top) holding a second component of 10+ pixels
  int paths = 0;
  int branches_in_trachea = 0;    // attached between 10 slices above bronchus_k and 6 below the top
  double skeleton_radius_mm = 0;  // max DFB of the centerline in the trachea
  double lumen_radius_mm = 0;     // median equivalent radius sqrt(area / pi) of its axial slices there
  Lumen perpendicular;            // the same on planes perpendicular to its axis
  std::string output;
};

// `trachea_from_k` >= 0: the trachea's lowest slice, as found on another region (a striped
// lumen's slices break into pieces that are not bronchi).
TracheaReport trachea_of(const fs::path& dir, const std::string& mode, int64_t trachea_from_k = -1) {
  const fs::path ct = testing::shared_data("lidc-idri-0314-chest-ct/dicom");
  TracheaReport t;
  const auto r = testing::run_cli("skeleton " + q(ct) + " " + mode + " --seed 240,236,260 --source-side highest-slice -f -o " +
                                  q(dir / "a.skel.json"));
  const auto m = testing::run_cli("region " + q(ct) + " " + mode + " --seed 240,236,260 -q -f -o " + q(dir / "a.nrrd"));
  t.output = r.output + m.output;
  if (r.exit_status != 0 || m.exit_status != 0) return t;
  const ScalarVolume mask = read_scan(dir / "a.nrrd");
  const Skeleton s = read_skeleton_json(dir / "a.skel.json");
  const int64_t top = mask.geometry.dims[2] - 1;
  // The carina: going down from the top, the first slice whose two largest components each
  // hold a third of the slice above's largest.
  // Above it, a bronchus may leave the trachea (here one of the right lung's, at k = 199-214:
  // a real branch): the trachea is taken from 10 slices above the highest slice holding a
  // second component of at least 10 pixels.
  int64_t above = 0;
  const int64_t hi = top - 6;  // off the scan's cut through the neck
  for (int64_t k = top; k > 0 && t.carina_k < 0; --k) {
    const std::vector<int64_t> a = slice_areas(mask, k);
    if (a.size() >= 2 && 3 * a[1] >= above && 3 * a[0] >= above && above > 0) t.carina_k = k;
    if (t.bronchus_k < 0 && k < hi && a.size() >= 2 && a[1] >= 10) t.bronchus_k = k;
    if (!a.empty()) above = a[0];
  }
  const int64_t lo = trachea_from_k >= 0 ? trachea_from_k : t.bronchus_k + 10;
  if (lo > hi) return t;
  t.paths = static_cast<int>(s.paths.size());
  for (size_t p = 1; p < s.paths.size(); ++p) {
    const auto& b = s.paths[p];
    const int64_t k = s.paths[static_cast<size_t>(*b.parent)].ijk[static_cast<size_t>(*b.parent_index)][2];
    t.branches_in_trachea += k >= lo && k <= hi;
  }
  const auto& c = s.centerline();
  for (size_t n = 0; n < c.ijk.size(); ++n)
    if (c.ijk[n][2] >= lo && c.ijk[n][2] <= hi) t.skeleton_radius_mm = std::max(t.skeleton_radius_mm, double(c.radius_mm[n]));
  std::vector<double> r_eq;
  const double pixel = mask.geometry.spacing_mm.x * mask.geometry.spacing_mm.y;
  for (int64_t k = lo; k <= hi; ++k) r_eq.push_back(std::sqrt(double(slice_areas(mask, k).at(0)) * pixel / M_PI));
  std::sort(r_eq.begin(), r_eq.end());
  t.lumen_radius_mm = r_eq[r_eq.size() / 2];
  t.perpendicular = perpendicular_lumen(mask, lo, hi);
  return t;
}

TEST(AirwayCommand, ChestCtTracheaHasNoFalseBranches) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const fs::path dir = testing::scratch_dir();
  const TracheaReport after = trachea_of(dir, "--airway");
  ASSERT_GT(after.carina_k, 0) << after.output;
  ASSERT_GT(after.bronchus_k, after.carina_k) << after.output;
  ASSERT_LT(after.bronchus_k + 10, 250) << after.output;  // at least 2 cm of trachea
  const TracheaReport before = trachea_of(dir, "--threshold=-1024:-950", after.bronchus_k + 10);
  std::cout << "carina slice " << after.carina_k << ", trachea from slice " << after.bronchus_k + 10 << "; --airway: " << after.paths << " paths, "
            << after.branches_in_trachea << " branches in the trachea, radius " << after.skeleton_radius_mm
            << " mm (skeleton) vs " << after.lumen_radius_mm << " mm (slices); -1024:-950: " << before.paths
            << " paths, " << before.branches_in_trachea << " in the trachea, radius " << before.skeleton_radius_mm
            << " vs " << before.lumen_radius_mm << " mm\n"
            << "perpendicular to the trachea's axis (tilted " << after.perpendicular.tilt_deg
            << " degrees): equivalent radius max " << after.perpendicular.max_equivalent_mm << " median "
            << after.perpendicular.median_equivalent_mm << " mm, inscribed max " << after.perpendicular.max_inscribed_mm
            << " mm\n";
  EXPECT_TRUE(contains(after.output, "airway window -1024:")) << after.output;
  EXPECT_EQ(after.branches_in_trachea, 0) << after.output;
  EXPECT_GE(before.branches_in_trachea, 3);  // the striped lumen the airway mode replaces
  // The trachea's radius: the centerline's largest DFB there against the lumen on planes
  // perpendicular to its axis (axial slices are oblique ellipses and overstate it): within
  // 10% of the largest equivalent radius and of the largest inscribed radius there. The
  // striped lumen's skeleton falls short by a quarter.
  const Lumen& lumen = after.perpendicular;
  EXPECT_GT(after.skeleton_radius_mm, 0.9 * lumen.max_equivalent_mm);
  EXPECT_LT(after.skeleton_radius_mm, 1.1 * lumen.max_equivalent_mm);
  EXPECT_NEAR(after.skeleton_radius_mm, lumen.max_inscribed_mm, 0.1 * lumen.max_inscribed_mm);
  EXPECT_LT(before.skeleton_radius_mm, 0.8 * lumen.max_inscribed_mm);
  EXPECT_GT(lumen.median_equivalent_mm, 6.5);
  EXPECT_LT(lumen.median_equivalent_mm, 10.0);
  EXPECT_GT(after.lumen_radius_mm, 7.5);  // axial slices: about 9 mm
  EXPECT_LT(after.lumen_radius_mm, 11.0);
  // Into both lungs: the tree has its segmental bronchi. Three levels of branches end in
  // 21 tips below the carina in the right lung (low i) and 26 in the left.
  EXPECT_GE(after.paths, 8);
  const fs::path ct = testing::shared_data("lidc-idri-0314-chest-ct/dicom");
  const auto deep = testing::run_cli("skeleton " + q(ct) + " --airway --seed 240,236,260 --source-side highest-slice " +
                                     "--levels 3 -q -f -o " + q(dir / "l3.skel.json"));
  ASSERT_EQ(deep.exit_status, 0) << deep.output;
  const Skeleton tree = read_skeleton_json(dir / "l3.skel.json");
  int right = 0, left = 0, in_trachea = 0;
  for (const auto& p : tree.paths) {
    const auto& tip = p.ijk.front();
    if (tip[2] < after.carina_k) (tip[0] < 236 ? right : left) += 1;
    if (!p.parent) continue;
    const int64_t k = tree.paths[static_cast<size_t>(*p.parent)].ijk[static_cast<size_t>(*p.parent_index)][2];
    in_trachea += k >= after.bronchus_k + 10 && k <= 268;
  }
  std::cout << "--levels 3: " << tree.paths.size() << " paths, tips below the carina " << right << " right, " << left
            << " left; " << in_trachea << " attached in the trachea\n";
  EXPECT_GE(right, 10);
  EXPECT_GE(left, 10);
  EXPECT_EQ(in_trachea, 0);
}

}  // namespace
}  // namespace skelnav
