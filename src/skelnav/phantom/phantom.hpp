#pragma once
// Synthetic CT-like volumes with analytic ground truth (issue 4, "Phantoms").
//
// Sections: truth data (PhantomCurve, PhantomTruth) · the phantom (Phantom) ·
// options and generators (colon, tree, ribcage) · truth JSON.
//
// Each generator returns a CT volume in HU (float), the analytic navigable region as a
// 0/1 mask on the same grid, and the truth: the centerline curves in mm (LPS, the
// volume's geometry maps them to continuous ijk) with the tube radius along them,
// and the tips of every branch.
//
//   colon   : a tortuous closed tube laid out like a colon, from a "rectum" (low slices,
//             small k) to a "cecum"; air lumen near -1000 HU, a 3 mm wall ~40 HU, fat
//             ~-100 HU around, a soft-tissue body outline (so the air outside the body is
//             a separate component), a spine, Gaussian noise. Default (scale 1):
//             512x512x361 at 0.7x0.7x1.0 mm, about 1.4-1.5 m long, radius about 8-28 mm
//             with haustral folds, about 2.8M lumen voxels. Parts of the axis far apart
//             along it stay farther apart than ra + rb + 2 walls + 4 mm. lumen = the air.
//   tree    : a branching airway-like tube tree: a trunk from near the top slice
//             downward, `levels` levels of bifurcations (2^levels tips), radius and length
//             shrinking per level; air lumen with a wall, in lung-like tissue (-850 HU)
//             inside a body outline. lumen = the air inside the tree.
//   ribcage : a spine (vertical bone cylinder) with `ribs` curved ribs attached in
//             left/right pairs; bone 450-900 HU, lungs inside, soft tissue and fat
//             around. lumen = the bone.
//
// Truth: curves[0] is the main centerline from the source end (rectum for the colon,
// trachea top for the tree, spine bottom for the ribcage) to the far end; curves[i>0]
// are branches (level >= 1, parent = index of the curve they leave, starting on its
// axis), each ordered from its attachment point to its tip. For the tree, curves are the
// longest-path decomposition (curve 0 reaches the tip farthest along the tree).
// tips_mm[c] is the last point of curves[c] (for the colon: just the cecum end).
// Points are dense (step <= min(0.25 mm, half the smallest voxel spacing)).
// radius_mm[i] is the analytic radius at points_mm[i]: a tube is the set of points whose
// nearest axis point q is closer than radius(q); curves combine as a union.
//
// Determinism: the result depends only on the options (the seed drives a fixed
// std::mt19937 stream, retried with sub-seeds until the layout checks pass; noise is a
// hash of the voxel index and the seed), never on ctx.threads, nor on the slabs painted. Cost:
// O(voxels) for the background plus O(tube volume) for the tubes (each segment is drawn only
// in the slab of voxels that project onto it), threaded over slices. A layout holds the truth
// and what draws it, not the voxels: any slab is painted on demand (PhantomLayout::paint), so a
// command can write a phantom larger than memory a slab at a time. A whole scale-1 colon: 94M
// voxels, 470 MB (float CT + byte mask), about 3 s of CPU. Thread safety: pure functions.
// Variants (issue 25): wall noise, bulges and side pockets on the tree, pockets and bulges
// on the colon, all off by default; bulges are part of the truth radius, the noise is
// not (the truth radius is the unperturbed wall's); pockets are listed in
// truth.pockets_mm. Cost: the noise about doubles the tree's tube rasterisation.
// Bad options (kind, scale outside (0, 4], levels/ribs/wall/variants out of range) throw
// InputError; so does a seed whose layout fails every retry (none of seeds 0-15 does).

#include <cstdint>
#include <functional>
#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/vec3.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav {

/// One analytic centerline: a dense polyline (mm, LPS) with the tube radius at each point.
struct PhantomCurve {
  std::vector<Vec3> points_mm;
  std::vector<double> radius_mm;  // same length as points_mm
  int level = 0;                  // 0: main centerline; >= 1: branch level
  int parent = -1;                // index in PhantomTruth::curves of the curve it leaves; -1 for curve 0
  /// Length along the polyline (mm).
  double length_mm() const;
};

struct PhantomTruth {
  std::vector<PhantomCurve> curves;  // curves[0]: main centerline, source end -> far end
  std::vector<Vec3> tips_mm;         // free ends of every branch and the far end of curves[0]
  Vec3 source_mm;                    // first point of curves[0]
  Vec3 end_mm;                       // last point of curves[0]
  // Blind side pockets (the side_pockets / pockets options): dead ends that are not
  // branches, so not tips. Ball centre (mm) and radius (mm); a pocket reaches its depth
  // beyond the wall, its centre lies at most 0.4 of its depth outside the wall.
  std::vector<Vec3> pockets_mm;
  std::vector<double> pocket_radius_mm;  // same length as pockets_mm
};

/// A phantom before its voxels: what it is, its grid, its truth, and a painter of any slab of
/// its volume, so a scan far larger than memory can be written slab by slab.
struct PhantomLayout {
  std::string kind;  // "colon", "tree", "ribcage", "bent-tube"
  uint32_t seed = 0;
  double scale = 1.0;
  Geometry grid;
  PhantomTruth truth;
  /// Paints slices [k0, k0 + slices): HU into ct_hu and the lumen (0/1) into lumen, each slices x
  /// ny x nx values, x fastest; either may be null. Exactly the values the whole volume has
  /// there, whatever the slab and the threads (threaded over the slices). Memory: a slice of
  /// distances a thread. One call at a time.
  std::function<void(int64_t k0, int64_t slices, float* ct_hu, uint8_t* lumen, const RunContext& ctx)> paint;
};

struct Phantom {
  std::string kind;   // "colon", "tree", "ribcage"
  uint32_t seed = 0;  // the options that made it (also written to the truth JSON)
  double scale = 1.0;
  ScalarVolume ct;    // HU
  MaskVolume lumen;   // 1 = navigable (analytic air lumen / bone), 0 elsewhere; same grid as ct
  PhantomTruth truth;
};

// `scale` is a resolution factor: the anatomy (every length in mm, the truth curves) is
// the same at every scale for a given seed; dims = round(default dims * scale) and the
// spacing grows so that the physical extent stays the same. Valid: (0, 4]. The grid is
// centred on (0, 0, 0) mm with identity direction.

struct ColonPhantomOptions {
  uint32_t seed = 0;
  double scale = 1.0;           // 1: 512x512x361 at 0.7x0.7x1.0 mm (the paper's colon scans)
  double noise_hu = 20.0;       // standard deviation of the Gaussian noise (0: none)
  double radius_factor = 1.0;   // multiplies the template radii (about 13-26 mm before folds); [0.5, 1.2]
  double wall_mm = 3.0;         // colon wall thickness (0, 10]
  double fold_depth = 0.35;     // haustral folds: relative constriction of the radius, [0, 0.8)
  double fold_period_mm = 30.0; // distance between folds (about +-15% per seed), >= 10
  // Hard walls for branch detection (issue 25); off by default (see TreePhantomOptions).
  int pockets = 0;               // blind pockets along the colon, 2 local radii or more off both ends; [0, 60]
  double pocket_depth = 0.5;     // how far a pocket reaches beyond the (folded) wall, in local radii; (0, 1]
  int bulges = 0;                // local widenings along the colon, each 1-2 radii long (one that would
                                 // leave the body is dropped); [0, 60]
  double bulge_amplitude = 0.35; // relative widening at a bulge's centre (each U(0.6, 1) of it); (0, 0.6]
};

struct TreePhantomOptions {
  uint32_t seed = 0;
  double scale = 1.0;            // 1: 256x256x256 at 1 mm
  int levels = 3;                // bifurcation levels (1..4): 2^levels tips
  double noise_hu = 20.0;
  double trunk_radius_mm = 10.0; // each level multiplies it by about 0.7-0.8; [4, 14]
  double wall_mm = 2.0;
  // Hard walls for branch detection (issue 25); all off by default (the defaults give the
  // same phantom as before they existed). A variant that makes the layout fail is retried
  // with the next sub-seed like any other.
  double wall_noise = 0;         // smooth random radial wall perturbation, relative to the local radius: the
                                 // wall lies within (1 +- wall_noise) r; harmonics of 1-3 radii along the
                                 // axis and 0-3 turns around it; [0, 0.3]
  int bulges = 0;                // local widenings per truth curve, each 1-2 radii long; [0, 20]
  double bulge_amplitude = 0.35; // relative widening at a bulge's centre (each U(0.6, 1) of it); (0, 0.6]
  int side_pockets = 0;          // blind pockets per truth curve (dead ends that are not branches); [0, 20]
  double pocket_depth = 0.5;     // how far a pocket reaches beyond the wall, in local radii; (0, 1]
};

struct RibcagePhantomOptions {
  uint32_t seed = 0;
  double scale = 1.0;      // 1: 512x512x247 at 0.7x0.7x1.25 mm (the paper's second experiment)
  int ribs = 24;           // even, 2..26: ribs/2 left-right pairs along the spine
  double noise_hu = 20.0;
};

/// A single tube bending through a chain of arcs (bent_tube_phantom.cpp), for centerline
/// accuracy through bends, radius changes, folds and thick slices. The grid is the axis's
/// box plus the largest radius and 3 voxels, at `spacing_mm`; the tube is air (-1000 HU) in
/// soft tissue (40 HU). Truth: one curve from the source end to the far end. Rounded ends
/// (the tube's cap is a half ball about the axis's end point) unless flat_ends, which cuts
/// the tube across the axis at both end points.
struct BentTubePhantomOptions {
  uint32_t seed = 0;               // tilts of the bends out of their plane
  Vec3 spacing_mm{0.7, 0.7, 1.6};
  double radius_mm = 8;            // at the source end; [1, 40]
  double radius_ratio = 1;         // radius at the far end / at the source end (smooth); [0.2, 5]
  double bend_ratio = 2;           // bend radius / tube radius there; [1.2, 20]
  double turn_deg = 110;           // each bend turns so much; [0, 170]
  int bends = 6;                   // [0, 20]
  double run_radii = 3;            // straight run before, between and after the bends, in radii
  double fold_depth = 0;           // haustral folds: relative constriction of the radius, [0, 0.8)
  double fold_period_radii = 3;    // distance between folds, in local radii (>= 1)
  bool flat_ends = false;
  double noise_hu = 0;
};
// The layouts (cheap: the truth and what draws it; the voxels come from paint), and the whole
// phantoms (paint_phantom of the layout).
// ctx: progress and cancel of the layout's search.
PhantomLayout bent_tube_phantom_layout(const BentTubePhantomOptions& options = {}, const RunContext& ctx = {});
PhantomLayout colon_phantom_layout(const ColonPhantomOptions& options = {}, const RunContext& ctx = {});
PhantomLayout tree_phantom_layout(const TreePhantomOptions& options = {}, const RunContext& ctx = {});
PhantomLayout ribcage_phantom_layout(const RibcagePhantomOptions& options = {}, const RunContext& ctx = {});

/// Every voxel of the layout painted into a Phantom (ct and lumen on the layout's grid).
Phantom paint_phantom(const PhantomLayout& layout, const RunContext& ctx = {});

Phantom make_bent_tube_phantom(const BentTubePhantomOptions& options = {}, const RunContext& ctx = {});
Phantom make_colon_phantom(const ColonPhantomOptions& options = {}, const RunContext& ctx = {});
Phantom make_tree_phantom(const TreePhantomOptions& options = {}, const RunContext& ctx = {});
Phantom make_ribcage_phantom(const RibcagePhantomOptions& options = {}, const RunContext& ctx = {});

/// The grid a phantom of `kind` gets at `scale`, without building it (cheap); unknown
/// kind or bad scale -> InputError.
Geometry phantom_grid(const std::string& kind, double scale);

/// The layout of the phantom named `kind` ("colon", "tree", "ribcage") with its default
/// options but the given seed and scale; unknown kind -> InputError naming the known ones.
/// (For other options call the *_phantom_layout functions.) make_phantom paints it whole.
PhantomLayout phantom_layout(const std::string& kind, uint32_t seed, double scale, const RunContext& ctx = {});
Phantom make_phantom(const std::string& kind, uint32_t seed, double scale, const RunContext& ctx = {});

/// The truth as JSON text (format "skelnav-phantom-truth", version 1; see docs/phantoms.md):
/// volume geometry, source/end, tips, and every curve in mm and in continuous ijk with radius.
/// A layout's truth needs the lumen's voxel count, which only painting finds.
std::string phantom_truth_json(const Phantom& phantom);
std::string phantom_truth_json(const PhantomLayout& layout, int64_t lumen_voxels);
/// Writes phantom_truth_json atomically (no partial file on failure). Callers link
/// skelnav_io too (write_file_atomically); the generators alone need only skelnav_core.
void write_phantom_truth_json(const Phantom& phantom, const std::filesystem::path& path);
void write_phantom_truth_json(const PhantomLayout& layout, int64_t lumen_voxels, const std::filesystem::path& path);

}  // namespace skelnav
