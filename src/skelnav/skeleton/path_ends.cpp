// The end of a path moved onto the lumen's axis (path_ends.hpp).

#include "skelnav/skeleton/path_ends.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <unordered_set>

#include "skelnav/core/neighbourhood.hpp"

namespace skelnav {
namespace {

// Step 1: the index where the path's DFB stops rising (the top of the ramp from the wall):
// the first point from which no more than `slack_mm` of DFB is to be gained within the next
// (its DFB + 6 slack) of path (a path can run along the wall for a voxel or two first). From a rounded end's wall the DFB rises about 1 mm per mm up
// to the centre of the end's half ball, then stays; from the corner of a flat cut it rises
// up to the apex of the cone of balls touching both the cut and the wall.
size_t ramp_top(const Region& region, std::span<const float> dfb_mm, std::span<const int64_t> path,
                double slack_mm, bool whole_lumen) {
  std::vector<double> arc{0.0};
  for (size_t i = 1; i < path.size(); ++i)
    arc.push_back(arc.back() + distance(region.mm_of(path[i - 1]), region.mm_of(path[i])));
  // whole_lumen: the lumen's radius near the end, the largest DFB within 3 of it (and 4 slack)
  // of the end; a top below half of it is a flat stretch along the wall, not the top of the ramp
  // (the tree's path to a rim voxel can run along the wall for a few voxels first). Not for a
  // side sub-tree: its path runs on into the parent's wider lumen.
  double lumen = 0;
  for (size_t i = 0; whole_lumen && i < path.size() && arc[i] <= 3 * lumen + 4 * slack_mm; ++i)
    lumen = std::max(lumen, static_cast<double>(dfb_mm[static_cast<size_t>(path[i])]));
  for (size_t i = 0; i < path.size(); ++i) {
    const double here = dfb_mm[static_cast<size_t>(path[i])];
    if (here < 0.5 * lumen) continue;
    const double window = here + 6 * slack_mm;
    double ahead = here;
    for (size_t j = i + 1; j < path.size() && arc[j] - arc[i] <= window; ++j)
      ahead = std::max(ahead, static_cast<double>(dfb_mm[static_cast<size_t>(path[j])]));
    if (ahead - here <= slack_mm) return i;
  }
  return path.size() - 1;
}

// The lumen's direction at path[top], pointing out of the end: from the path's point two
// radii farther in (beyond the top of the ramp the path follows the axis) to path[top].
Vec3 direction_out(const Region& region, std::span<const int64_t> path, size_t top, double radius_mm) {
  double arc = 0;
  size_t far = top;
  for (size_t i = top; i + 1 < path.size() && arc < 2 * radius_mm; ++i) {
    arc += distance(region.mm_of(path[i]), region.mm_of(path[i + 1]));
    far = i + 1;
  }
  Vec3 d = region.mm_of(path[top]) - region.mm_of(path[far]);
  if (norm(d) == 0) d = region.mm_of(path[0]) - region.mm_of(path.back());
  return norm(d) > 0 ? d / norm(d) : Vec3{0, 0, 1};
}

// The lumen's radius beyond the ramp: the largest DFB on the path within two of the top's
// DFB farther in.
double radius_beyond(const Region& region, std::span<const float> dfb_mm, std::span<const int64_t> path,
                     size_t top) {
  const double top_dfb = dfb_mm[static_cast<size_t>(path[top])];
  double arc = 0, largest = top_dfb;
  for (size_t i = top; i + 1 < path.size() && arc < 2 * top_dfb; ++i) {
    arc += distance(region.mm_of(path[i]), region.mm_of(path[i + 1]));
    largest = std::max(largest, static_cast<double>(dfb_mm[static_cast<size_t>(path[i + 1])]));
  }
  return largest;
}

// The voxel nearest the centroid of a set of region voxels (ties: the smaller index).
int64_t nearest_to_centroid(const Region& region, const std::vector<int64_t>& voxels) {
  Vec3 sum;
  for (int64_t v : voxels) sum += region.mm_of(v);
  const Vec3 centroid = sum / static_cast<double>(voxels.size());
  int64_t best = voxels.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (int64_t v : voxels) {
    const double d = distance(region.mm_of(v), centroid);
    if (d < best_d || (d == best_d && v < best)) best_d = d, best = v;
  }
  return best;
}

// Step 2. The region voxels connected to `top` that lie ahead of it (along `axis`, out of
// the end) within `reach_mm`: the end's cap. Its last half radius holds a slab of the whole
// lumen at a flat cut, a small cap at a dome. At a cut the end is the centre of the cut's face;
// at a dome, the centre of the layer one radius short of the tip (the centre of the dome's ball).
int64_t cap_centre(const Region& region, int64_t top, double radius_mm, const Vec3& axis, double reach_mm) {
  const Geometry& g = region.box_geometry();
  // Half the voxel's extent along the axis: a layer twice that thick is connected
  // (26-neighbours) wherever the lumen crosses it.
  const double half_thickness = 0.5 * (std::abs(axis.x) * g.spacing_mm.x + std::abs(axis.y) * g.spacing_mm.y +
                                       std::abs(axis.z) * g.spacing_mm.z);
  const Vec3 origin = region.mm_of(top);
  const auto nbrs = neighbours26(g);
  std::vector<int64_t> cap{top};
  std::vector<double> ahead_mm{0.0};
  // Taken into the cap: a bit per region voxel, tested before the voxel's position is computed
  // (most of a cap voxel's 26 neighbours are in it already).
  std::vector<uint64_t> seen(static_cast<size_t>((region.size() + 63) / 64), 0);
  const auto mark = [&seen](int64_t b) { seen[static_cast<size_t>(b >> 6)] |= uint64_t{1} << (b & 63); };
  mark(top);
  for (size_t head = 0; head < cap.size(); ++head) {
    const int64_t box_v = region.box_index_of(cap[head]);
    for (const Neighbour& nb : nbrs) {
      const int64_t b = region.region_index(box_v + nb.offset);
      if (b < 0 || ((seen[static_cast<size_t>(b >> 6)] >> (b & 63)) & 1u)) continue;
      const Vec3 d = region.mm_of(b) - origin;
      const double u = dot(d, axis);
      if (u < -half_thickness || norm(d) > reach_mm) continue;
      mark(b);
      cap.push_back(b);
      ahead_mm.push_back(u);
    }
  }
  const double farthest = *std::max_element(ahead_mm.begin(), ahead_mm.end());
  // The ball of a rounded end lies one radius short of the dome's tip (the ramp's top can
  // lie short of it: the far voxel it rose from may lie on the side wall before the dome).
  const double ball_centre_ahead = std::max(0.0, farthest - radius_mm);
  std::vector<int64_t> last_layer, through_ball;
  int64_t in_last_half_radius = 0;
  for (size_t i = 0; i < cap.size(); ++i) {
    // (Strictly within one voxel's extent of the farthest: an axis-aligned cut is one layer.)
    if (ahead_mm[i] > farthest - 2 * half_thickness + 1e-6) last_layer.push_back(cap[i]);
    if (std::abs(ahead_mm[i] - ball_centre_ahead) <= half_thickness) through_ball.push_back(cap[i]);
    in_last_half_radius += ahead_mm[i] >= farthest - 0.5 * radius_mm;
  }
  if (through_ball.empty()) through_ball.push_back(top);
  // A cut or a dome? The lumen's last half radius holds a slab of about pi r^2 * r / 2 = 1.57 r^3
  // at a cut, a cap of 5 pi r^3 / 24 = 0.65 r^3 at a dome (whatever small error the axis's
  // direction has: the farthest layer alone is a sliver when the cut is not quite across it).
  const double voxel_mm3 = g.spacing_mm.x * g.spacing_mm.y * g.spacing_mm.z;
  const bool cut = static_cast<double>(in_last_half_radius) * voxel_mm3 >= 1.1 * radius_mm * radius_mm * radius_mm;
  if (cut) {
    // The cut's face: the voxels of the last half radius whose neighbour one step out along the
    // axis lies outside the region; its centroid is the cut's centre even when the axis is a
    // little off the face's normal.
    std::vector<int64_t> face;
    const Index3 out{std::llround(axis.x), std::llround(axis.y), std::llround(axis.z)};
    for (size_t i = 0; i < cap.size(); ++i) {
      if (ahead_mm[i] < farthest - 0.5 * radius_mm) continue;
      const Index3 v = region.box_ijk_of(cap[i]);
      if (region.region_index_box_ijk(v[0] + out[0], v[1] + out[1], v[2] + out[2]) < 0) face.push_back(cap[i]);
    }
    if (!face.empty()) return nearest_to_centroid(region, face);
  }
  return nearest_to_centroid(region, cut ? last_layer : through_ball);
}

// The index axis on whose first or last scan slice region voxel v lies, or -1: there the
// lumen leaves the scan (the trachea at the top of a chest CT), a cut whatever the DFB says.
int border_axis(const Region& region, int64_t v) {
  const Index3 ijk = region.scan_ijk_of(v);
  const Index3& dims = region.scan_geometry().dims;
  for (int a = 0; a < 3; ++a)
    if (dims[a] > 1 && (ijk[a] == 0 || ijk[a] == dims[a] - 1)) return a;
  return -1;
}

// The centre of the region's voxels on the border slice of `v` (across index axis `axis`)
// connected to it within `reach_mm`.
int64_t border_cut_centre(const Region& region, int64_t v, int axis, double reach_mm) {
  const int64_t slice = region.scan_ijk_of(v)[axis];
  const Vec3 origin = region.mm_of(v);
  const auto nbrs = neighbours26(region.box_geometry());
  std::vector<int64_t> cut{v};
  std::unordered_set<int64_t> seen{v};
  for (size_t head = 0; head < cut.size(); ++head) {
    const int64_t box_c = region.box_index_of(cut[head]);
    for (const Neighbour& nb : nbrs) {
      if (nb.step[axis] != 0) continue;
      const int64_t b = region.region_index(box_c + nb.offset);
      if (b < 0 || region.scan_ijk_of(b)[axis] != slice || distance(region.mm_of(b), origin) > reach_mm ||
          !seen.insert(b).second)
        continue;
      cut.push_back(b);
    }
  }
  return nearest_to_centroid(region, cut);
}

}  // namespace

// DFB at voxel centres is off the true distance by up to half a voxel either way.
double dfb_slack_mm(const Region& region) {
  const Vec3& s = region.scan_geometry().spacing_mm;
  return 0.5 * std::max({s.x, s.y, s.z});
}

size_t ramp_top_of_path(const Region& region, std::span<const float> dfb_mm, std::span<const int64_t> path) {
  return path.size() < 2 ? 0 : ramp_top(region, dfb_mm, path, dfb_slack_mm(region), false);
}

int64_t axis_end_of_path(const Region& region, std::span<const float> dfb_mm, std::span<const int64_t> path,
                         bool whole_lumen) {
  if (path.size() < 2) return path.empty() ? -1 : path[0];
  const double slack_mm = dfb_slack_mm(region);
  const size_t top = ramp_top(region, dfb_mm, path, slack_mm, whole_lumen);
  const double radius = radius_beyond(region, dfb_mm, path, top);
  if (const int axis = border_axis(region, path[0]); axis >= 0)
    return border_cut_centre(region, path[0], axis, 3 * radius + 4 * slack_mm);
  const Vec3 axis = direction_out(region, path, top, radius);
  return cap_centre(region, path[top], radius, axis, 3 * radius + 4 * slack_mm);
}

}  // namespace skelnav
