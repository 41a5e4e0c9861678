#include "skelnav/segment/airway_region.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <queue>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/segment/components_impl.hpp"
#include "skelnav/segment/fill_holes.hpp"

namespace skelnav {
namespace {

std::string ijk_text(const Index3& p) {
  return "(" + std::to_string(p[0]) + "," + std::to_string(p[1]) + "," + std::to_string(p[2]) + ")";
}

// A frontier voxel: its value, then its index (the tie-break that makes the order deterministic).
struct Entry {
  float value;
  int64_t linear;
};
struct Later {
  bool operator()(const Entry& a, const Entry& b) const {
    return a.value != b.value ? a.value > b.value : a.linear > b.linear;
  }
};

void check_options(const AirwayOptions& o) {
  if (o.connectivity != 6 && o.connectivity != 26)
    throw InputError("connectivity " + std::to_string(o.connectivity) + " is not supported; use 6 or 26");
  if (!(o.step_hu > 0) || !std::isfinite(o.step_hu))
    throw InputError("airway: the threshold step must be > 0 HU (got " + number_text(o.step_hu) + ")");
  if (!(o.lower_hu < o.max_upper_hu))
    throw InputError("airway: the lower end " + number_text(o.lower_hu) + " HU must lie below the highest upper "
                     "threshold " + number_text(o.max_upper_hu) + " HU");
  if (!(o.leak_factor > 1) || !(o.settled_growth > 0))
    throw InputError("airway: leak_factor must be > 1 and settled_growth > 0");
}

// The median value of the seed's 3x3x3 neighbourhood (clipped to the scan): the lumen's
// own air around the seed. The curve cannot have settled below it (the level has not yet
// admitted half of the air there).
float local_median(const ScalarVolume& scan, const Index3& s) {
  std::vector<float> values;
  for (int64_t dk = -1; dk <= 1; ++dk)
    for (int64_t dj = -1; dj <= 1; ++dj)
      for (int64_t di = -1; di <= 1; ++di) {
        const Index3 p{s[0] + di, s[1] + dj, s[2] + dk};
        if (scan.geometry.contains(p) && std::isfinite(scan.at(p))) values.push_back(scan.at(p));
      }
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// One slice's holes (fill_slice_holes), with its own scratch buffers.
struct SliceHoleScratch {
  std::vector<int32_t> label;
  std::vector<int64_t> area;  // by label: region components (positive labels), holes (negative)
  std::vector<int64_t> stack, members;
};

int64_t fill_holes_of_slice(std::vector<uint8_t>& inside, const Index3& dims, int axis, int64_t c, double max_fraction,
                            SliceHoleScratch& s) {
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  const int64_t nu = dims[u], nw = dims[w];
  const int64_t stride[3] = {1, dims[0], dims[0] * dims[1]};
  std::vector<int32_t>& label = s.label;
  std::vector<int64_t>& area = s.area;
  std::vector<int64_t>& stack = s.stack;
  std::vector<int64_t>& members = s.members;
  int64_t filled = 0;
  const int64_t base = c * stride[axis];
  auto voxel = [&](int64_t a, int64_t b) { return base + a * stride[u] + b * stride[w]; };
  label.assign(static_cast<size_t>(nu * nw), 0);
  // Region components, 8-connected in the slice.
  area.assign(1, 0);
  for (int64_t b = 0; b < nw; ++b)
    for (int64_t a = 0; a < nu; ++a) {
      if (!inside[static_cast<size_t>(voxel(a, b))] || label[static_cast<size_t>(a + nu * b)]) continue;
      const int32_t id = static_cast<int32_t>(area.size());
      area.push_back(0);
      stack.assign(1, a + nu * b);
      label[static_cast<size_t>(a + nu * b)] = id;
      while (!stack.empty()) {
        const int64_t p = stack.back();
        stack.pop_back();
        ++area[id];
        const int64_t pa = p % nu, pb = p / nu;
        for (int64_t db = -1; db <= 1; ++db)
          for (int64_t da = -1; da <= 1; ++da) {
            const int64_t qa = pa + da, qb = pb + db;
            if (qa < 0 || qb < 0 || qa >= nu || qb >= nw) continue;
            const int64_t q = qa + nu * qb;
            if (label[static_cast<size_t>(q)] || !inside[static_cast<size_t>(voxel(qa, qb))]) continue;
            label[static_cast<size_t>(q)] = id;
            stack.push_back(q);
          }
      }
    }
  if (area.size() == 1) return 0;
  // Background components, 4-connected; those off the slice's border are holes.
  for (int64_t b = 0; b < nw; ++b)
    for (int64_t a = 0; a < nu; ++a) {
      if (label[static_cast<size_t>(a + nu * b)]) continue;
      members.clear();
      stack.assign(1, a + nu * b);
      label[static_cast<size_t>(a + nu * b)] = -1;
      bool border = false;
      int64_t around = 0;  // the largest region component next to it
      while (!stack.empty()) {
        const int64_t p = stack.back();
        stack.pop_back();
        members.push_back(p);
        const int64_t pa = p % nu, pb = p / nu;
        border = border || pa == 0 || pb == 0 || pa == nu - 1 || pb == nw - 1;
        const int64_t next[4][2] = {{pa - 1, pb}, {pa + 1, pb}, {pa, pb - 1}, {pa, pb + 1}};
        for (const auto& n : next) {
          if (n[0] < 0 || n[1] < 0 || n[0] >= nu || n[1] >= nw) continue;
          const int64_t q = n[0] + nu * n[1];
          const int32_t l = label[static_cast<size_t>(q)];
          if (l > 0) {
            around = std::max(around, area[static_cast<size_t>(l)]);
          } else if (l == 0) {
            label[static_cast<size_t>(q)] = -1;
            stack.push_back(q);
          }
        }
      }
      const double hole = static_cast<double>(members.size());
      if (border || hole > max_fraction * (hole + static_cast<double>(around))) continue;
      for (const int64_t p : members) inside[static_cast<size_t>(voxel(p % nu, p / nu))] = 1;
      filled += static_cast<int64_t>(members.size());
    }
  return filled;
}

// Fills the holes of the region's slices normal to `axis` (0: x, 1: y, 2: z): background
// pixels that no 4-connected path of background pixels in the slice joins to the slice's
// border, when the hole is at most max_fraction of the 8-connected region component around
// it (plus the hole). `inside` is the box as bytes (1: region); holes become 1. Returns the
// voxels filled. Cost: O(box voxels), the slices over all cores (each writes only its own
// voxels, so the result is the same for any thread count).
int64_t fill_slice_holes(std::vector<uint8_t>& inside, const Index3& dims, int axis, double max_fraction) {
  std::vector<int64_t> filled(static_cast<size_t>(dims[axis]), 0);
  const RunContext all_cores;
  parallel_for(all_cores, 0, dims[axis], [&](int64_t c) {
    thread_local SliceHoleScratch scratch;
    filled[static_cast<size_t>(c)] = fill_holes_of_slice(inside, dims, axis, c, max_fraction, scratch);
  });
  int64_t total = 0;
  for (const int64_t f : filled) total += f;
  return total;
}
}  // namespace

AirwayLeak find_airway_leak(const std::vector<AirwayStep>& curve, float fill_level_hu, const AirwayOptions& o) {
  AirwayLeak leak;
  const int64_t n = static_cast<int64_t>(curve.size());
  if (n == 0) return leak;
  auto growth = [&](int64_t k) {
    return static_cast<double>(curve[k].voxels) / static_cast<double>(std::max<int64_t>(1, curve[k - 1].voxels)) - 1;
  };
  double flattest = 0;
  for (int64_t k = 1; k < n; ++k) {
    const double gk = growth(k);
    if (leak.settled_step < 0) {
      if (curve[k].upper_hu >= fill_level_hu && gk < o.settled_growth) {
        leak.settled_step = k;
        flattest = gk;
      }
      continue;
    }
    // The jump: leak_factor x in one step, or over up to leak_window_steps settled steps
    // (a leak that pours in over a few steps).
    const int64_t from = std::max(leak.settled_step, k - std::max<int64_t>(1, o.leak_window_steps));
    if (static_cast<double>(curve[k].voxels) >= o.leak_factor * static_cast<double>(curve[from].voxels) ||
        gk + 1 >= o.leak_factor) {
      leak.found = true;
      leak.base_step = gk + 1 >= o.leak_factor ? k - 1 : from;
      leak.leak_step = k;
      // The onset: back through the steps just before the jump that grew faster than
      // onset_factor x the flattest growth since settling (a leak that starts slowly).
      int64_t c = k - 1;
      while (c > leak.settled_step && growth(c) > o.onset_factor * flattest) --c;
      leak.chosen_step = c;
      leak.flattest_growth = flattest;
      return leak;
    }
    flattest = std::min(flattest, gk);
  }
  leak.flattest_growth = flattest;
  leak.chosen_step = n - 1;
  return leak;
}

AirwayResult airway_from_seed(const ScalarVolume& scan, const AirwayOptions& o) {
  check_options(o);
  const Geometry& g = scan.geometry;
  if (!g.contains(o.seed_ijk)) {
    throw InputError("airway seed " + ijk_text(o.seed_ijk) + " lies outside the volume (dims " +
                     std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) + "x" + std::to_string(g.dims[2]) +
                     "; voxel indices run from 0 to dims-1); give a voxel inside the trachea");
  }
  const float* v = scan.voxels.data();
  const float given_value = v[g.linear_index(o.seed_ijk)];
  if (!(given_value <= o.max_upper_hu)) {
    throw InputError("airway seed " + ijk_text(o.seed_ijk) + " has " + number_text(given_value) +
                     " HU, above " + number_text(o.max_upper_hu) +
                     " HU: it is not in air (airways hold air, about -1000 to -900 HU); move the seed into the "
                     "trachea's lumen (skelnav info, or a viewer, shows the values)");
  }
  // The flood starts from the darkest voxel of the seed's 3x3x3 neighbourhood (ties: the
  // lower index): a seed on a noise voxel of the lumen would otherwise start the curve high.
  Index3 start = o.seed_ijk;
  for (int64_t dk = -1; dk <= 1; ++dk)
    for (int64_t dj = -1; dj <= 1; ++dj)
      for (int64_t di = -1; di <= 1; ++di) {
        const Index3 p{o.seed_ijk[0] + di, o.seed_ijk[1] + dj, o.seed_ijk[2] + dk};
        if (!g.contains(p) || !(scan.at(p) >= o.lower_hu)) continue;
        const float x = scan.at(p), best = scan.at(start);
        if (x < best || (x == best && g.linear_index(p) < g.linear_index(start)) || !(best >= o.lower_hu)) start = p;
      }
  const int64_t seed = g.linear_index(start);
  const float seed_value = v[seed];
  if (!(seed_value <= o.max_upper_hu)) {
    throw InputError("airway seed " + ijk_text(o.seed_ijk) + " has " + number_text(seed_value) +
                     " HU, above " + number_text(o.max_upper_hu) +
                     " HU: it is not in air (airways hold air, about -1000 to -900 HU); move the seed into the "
                     "trachea's lumen (skelnav info, or a viewer, shows the values)");
  }
  if (!(seed_value >= o.lower_hu)) {
    throw InputError("airway seed " + ijk_text(o.seed_ijk) + " has " + number_text(seed_value) + " HU, below the " +
                     number_text(o.lower_hu) + " HU floor of the window; is the scan in HU?");
  }
  const float fill_level = local_median(scan, o.seed_ijk);

  // Levels on a grid of step_hu, from the first one that admits the seed.
  const double first_level = std::ceil(static_cast<double>(seed_value) / o.step_hu) * o.step_hu;
  auto level_of = [&](int64_t k) { return static_cast<float>(first_level + static_cast<double>(k) * o.step_hu); };

  const std::vector<detail::Offset> offsets = detail::neighbour_offsets(g, o.connectivity);
  detail::Bits seen(g.voxel_count());
  std::priority_queue<Entry, std::vector<Entry>, Later> frontier;
  std::vector<int64_t> popped;  // in pop order: the first V(t) of them are the component at t
  frontier.push({seed_value, seed});
  seen.set(seed);
  int64_t tested = 1;
  const float lo = o.lower_hu, cap = o.max_upper_hu;
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];

  AirwayResult result;
  std::vector<AirwayStep>& curve = result.curve;
  int64_t k = 0;
  float level = level_of(0);
  bool settled = false;
  int64_t bail_base = 0;
  while (true) {
    if (frontier.empty() || frontier.top().value > level) {
      // Step k is complete: every voxel of the component at `level` is popped.
      curve.push_back({level, static_cast<int64_t>(popped.size()), false});
      const AirwayLeak so_far = find_airway_leak(curve, fill_level, o);
      settled = so_far.settled_step >= 0;
      if (so_far.found) break;
      if (settled) {
        // The smallest count the next step's leak test compares with.
        const int64_t next = static_cast<int64_t>(curve.size());
        bail_base = curve[static_cast<size_t>(
                              std::max(so_far.settled_step, next - std::max<int64_t>(1, o.leak_window_steps)))]
                        .voxels;
      }
      if (frontier.empty()) break;  // the whole component below the cap is in
      ++k;
      level = level_of(k);
      if (level > cap) break;
      continue;
    }
    const Entry e = frontier.top();
    frontier.pop();
    popped.push_back(e.linear);
    // Bail out in the middle of a leaking step: it already holds leak_factor x the last step.
    if (settled && static_cast<double>(popped.size()) >= o.leak_factor * static_cast<double>(bail_base)) {
      curve.push_back({level, static_cast<int64_t>(popped.size()), true});
      break;
    }
    const int64_t l = e.linear;
    const int64_t i = l % nx, j = (l / nx) % ny, kk = l / (nx * ny);
    const bool interior = i > 0 && j > 0 && kk > 0 && i < nx - 1 && j < ny - 1 && kk < nz - 1;
    for (const detail::Offset& off : offsets) {
      if (!interior) {
        const int64_t a = i + off.di, b = j + off.dj, c = kk + off.dk;
        if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
      }
      const int64_t n = l + off.linear;
      if (seen.test(n)) continue;
      seen.set(n);
      ++tested;
      const float x = v[n];
      if (x >= lo && x <= cap) frontier.push({x, n});
    }
  }

  const AirwayLeak leak = find_airway_leak(curve, fill_level, o);
  result.leak = leak;
  result.fill_level_hu = fill_level;

  const AirwayStep& chosen = curve[static_cast<size_t>(leak.chosen_step)];
  result.lower_hu = o.lower_hu;
  result.upper_hu = chosen.upper_hu;
  result.window_voxels = chosen.voxels;
  std::vector<int64_t> indices(popped.begin(), popped.begin() + chosen.voxels);
  std::sort(indices.begin(), indices.end());
  detail::Stats stats(g, start);  // (the given seed may lie above the chosen level)
  for (int64_t l : indices) stats.add(l);
  ComponentReport report = stats.done();
  report.label = 1;
  Region region = region_from_scan_indices(g, indices);
  if (o.fill_holes) {
    // Slice holes first (they may seal a channel that leaves the lumen), then the enclosed cavities.
    if (o.max_slice_hole_fraction > 0) {
      const Index3 dims = region.box_dims();
      std::vector<uint8_t> inside(static_cast<size_t>(region.box_geometry().voxel_count()), 0);
      for (const int64_t b : region.box_indices()) inside[static_cast<size_t>(b)] = 1;
      for (int axis = 2; axis >= 0; --axis)
        result.slice_holes_filled += fill_slice_holes(inside, dims, axis, o.max_slice_hole_fraction);
      std::vector<int64_t> box_indices;
      for (int64_t b = 0; b < static_cast<int64_t>(inside.size()); ++b)
        if (inside[static_cast<size_t>(b)]) box_indices.push_back(b);
      region = Region::from_box_indices(g, region.box_min_ijk(), dims, std::move(box_indices));
    }
    HoleFillResult filled = fill_region_holes(region);
    result.holes_filled = filled.filled_voxels;
    region = std::move(filled.region);
  }
  Segmentation& s = result.segmentation;
  s.voxels_tested = tested;
  s.components = {report};
  s.selected = {report};
  s.regions.push_back(std::move(region));

  // The description: the window and the evidence for it.
  const std::string window = number_text(o.lower_hu) + ":" + number_text(chosen.upper_hu);
  std::string why;
  if (leak.found) {
    const AirwayStep& next = curve[static_cast<size_t>(leak.leak_step)];
    // The settled growth: the mean relative growth per step from settling to the choice.
    double per_step = 0;
    const int64_t a = leak.settled_step, b = leak.chosen_step;
    if (b > a && curve[a].voxels > 0)
      per_step = std::pow(static_cast<double>(curve[b].voxels) / static_cast<double>(curve[a].voxels),
                          1.0 / static_cast<double>(b - a)) - 1;
    const AirwayStep& base = curve[static_cast<size_t>(leak.base_step)];
    const double jump = static_cast<double>(next.voxels) / static_cast<double>(std::max<int64_t>(1, base.voxels));
    why = "chosen: the region grew " + number_text(100 * per_step, 2) + "% per " + number_text(o.step_hu) +
          " HU up to there";
    if (leak.leak_step > leak.chosen_step + 1) {
      const int64_t onset = leak.chosen_step + 1;
      why += ", faster from " + number_text(curve[onset].upper_hu) + " HU (" +
             std::to_string(curve[leak.leak_step - 1].voxels - chosen.voxels) + " voxels more by " +
             number_text(curve[leak.leak_step - 1].upper_hu) + " HU)";
    }
    why += std::string(", then ") + (next.lower_bound ? "over " : "") + number_text(jump, 3) + "x from " +
           number_text(base.upper_hu) + " to " + number_text(next.upper_hu) + " HU" +
           (next.lower_bound ? " (where the flood stopped)" : "") + ", a leak";
  } else if (chosen.upper_hu + o.step_hu <= o.max_upper_hu) {
    why = "no leak: nothing joins the region between " + number_text(chosen.upper_hu) + " and " +
          number_text(o.max_upper_hu) + " HU";
  } else if (leak.settled_step < 0) {
    why = "no leak found up to " + number_text(chosen.upper_hu) +
          " HU, and the region never settled: check the region (skelnav region -o region.nrrd)";
  } else {
    why = "no leak found up to " + number_text(chosen.upper_hu) + " HU (the highest level tried)";
  }
  result.reason = why + " (" + std::to_string(o.connectivity) + "-connected flood, " +
                  std::to_string(curve.size()) + " levels tried)";
  result.description = "airway window " + window + " HU (" + result.reason + ")";
  return result;
}

}  // namespace skelnav
