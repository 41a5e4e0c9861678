#include "skelnav/segment/navigable_region.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <type_traits>

#include "skelnav/core/error.hpp"
#include "skelnav/segment/components_impl.hpp"

namespace skelnav {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string ijk_text(const Index3& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%lld,%lld,%lld)", static_cast<long long>(p[0]), static_cast<long long>(p[1]),
                static_cast<long long>(p[2]));
  return buf;
}

std::string dims_text(const Index3& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

void check_connectivity(int c) {
  if (c != 6 && c != 26) {
    throw InputError("connectivity " + std::to_string(c) + " is not supported; use 6 (faces) or 26 (faces, edges, corners)");
  }
}

// Indices into `components` of the ones to keep, largest first (ties: lower label).
std::vector<size_t> choose(const std::vector<ComponentReport>& components, const ComponentChoice& choice,
                           const std::string& what) {
  std::vector<size_t> order(components.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (components[a].voxels != components[b].voxels) return components[a].voxels > components[b].voxels;
    return components[a].label < components[b].label;
  });
  if (!choice.all_components) return {order.front()};
  std::vector<size_t> keep;
  for (size_t i : order)
    if (components[i].voxels >= choice.min_component_voxels) keep.push_back(i);
  if (keep.empty()) {
    throw InputError("no component of " + what + " has at least " + std::to_string(choice.min_component_voxels) +
                     " voxels (the largest has " + std::to_string(components[order.front()].voxels) +
                     "); lower --min-component-voxels");
  }
  return keep;
}

template <class Pred>
Segmentation collect(const Geometry& g, const Pred& pred, int connectivity,
                     std::vector<ComponentReport> all, const std::vector<size_t>& keep, int64_t tested) {
  Segmentation s;
  s.voxels_tested = tested;
  for (size_t i : keep) {
    FloodResult f = detail::flood_component(g, pred, connectivity, all[i].first_ijk);
    s.voxels_tested += f.voxels_tested;
    s.regions.push_back(region_from_scan_indices(g, f.linear_indices));
    s.selected.push_back(all[i]);
  }
  s.components = std::move(all);
  return s;
}

}  // namespace

std::string describe_component(const ComponentReport& c) {
  char vol[64];
  std::snprintf(vol, sizeof vol, "%.2f ml", c.volume_ml);
  std::string text = std::to_string(c.voxels) + " voxels, " + vol + ", ijk " + ijk_text(c.min_ijk) + "-" +
                     ijk_text(c.max_ijk);
  if (c.touches_border) text += ", touches the scan border";
  return text;
}

namespace {

std::string value_text(float x) { return num(x); }
std::string value_text(int64_t x) { return std::to_string(x); }
bool is_unset(float x) { return x == 0 || std::isnan(x); }
bool is_unset(int64_t x) { return x == 0; }

template <class T>
[[noreturn]] void throw_empty_mask(const Volume<T>& mask, const MaskOptions& options) {
  if (!options.label) {
    throw InputError(options.name + " has no nonzero voxel, so the region would be empty; check that it is the "
                     "right mask (or use --threshold/--seed or --auto-lumen)");
  }
  std::set<T> present;
  for (const T x : mask.voxels) {
    if constexpr (std::is_floating_point_v<T>)
      if (std::isnan(x)) continue;
    present.insert(x);
    if (present.size() > 16) break;
  }
  std::string list;
  int shown = 0;
  for (const T x : present) {
    if (shown++ == 16) {
      list += ", ...";
      break;
    }
    list += (list.empty() ? "" : ", ") + value_text(x);
  }
  throw InputError("label " + std::to_string(*options.label) + " is not present in " + options.name +
                   " (values present: " + list + "); pass one of them to --label");
}

template <class T>
Segmentation region_of_mask(const Volume<T>& mask, const MaskOptions& options) {
  check_connectivity(options.choice.connectivity);
  const Geometry& g = mask.geometry;
  const T* v = mask.voxels.data();
  const int connectivity = options.choice.connectivity;
  const auto segment = [&](const auto& pred) {
    std::vector<ComponentReport> all = detail::label_components(g, pred, connectivity);
    if (all.empty()) throw_empty_mask(mask, options);
    const std::vector<size_t> keep = choose(all, options.choice, options.name);
    return collect(g, pred, connectivity, std::move(all), keep, g.voxel_count());
  };
  if (options.label) {
    // A float mask compares the label as a float (as its values were read).
    const T label = static_cast<T>(*options.label);
    return segment([v, label](int64_t l) { return v[l] == label; });
  }
  return segment([v](int64_t l) { return !is_unset(v[l]); });
}

}  // namespace

Segmentation region_from_mask(const ScalarVolume& mask, const MaskOptions& options) {
  return region_of_mask(mask, options);
}

Segmentation region_from_mask(const LabelVolume& labels, const MaskOptions& options) {
  return region_of_mask(labels, options);
}

Index3 seed_ijk_from_mm(const Geometry& g, const Vec3& xyz_mm) {
  const Vec3 c = g.mm_to_index(xyz_mm);
  Index3 ijk{};
  for (int a = 0; a < 3; ++a) {
    const double r = std::floor(c[a] + 0.5);
    if (!std::isfinite(c[a]) || r < 0 || r > static_cast<double>(g.dims[a] - 1)) {
      const Vec3 lo = g.index_to_mm({0, 0, 0});
      const Vec3 hi = g.index_to_mm(to_vec3({g.dims[0] - 1, g.dims[1] - 1, g.dims[2] - 1}));
      throw InputError("seed (" + num(xyz_mm.x) + "," + num(xyz_mm.y) + "," + num(xyz_mm.z) +
                       ") mm lies outside the volume (continuous index (" + num(c.x) + "," + num(c.y) + "," +
                       num(c.z) + "); the scan's corner voxels are at (" + num(lo.x) + "," + num(lo.y) + "," +
                       num(lo.z) + ") and (" + num(hi.x) + "," + num(hi.y) + "," + num(hi.z) +
                       ") mm, LPS); give a point inside the scan");
    }
    ijk[a] = static_cast<int64_t>(r);
  }
  return ijk;
}

Segmentation region_from_seed(const ScalarVolume& scan, const SeedOptions& o) {
  check_connectivity(o.connectivity);
  const Geometry& g = scan.geometry;
  if (!(o.lo <= o.hi)) {
    throw InputError("threshold window " + num(o.lo) + ":" + num(o.hi) + " is empty; give LO:HI with LO <= HI");
  }
  if (!g.contains(o.seed_ijk)) {
    throw InputError("seed " + ijk_text(o.seed_ijk) + " lies outside the volume (dims " + dims_text(g.dims) +
                     "; voxel indices run from 0 to dims-1); give a voxel inside the scan");
  }
  const float* v = scan.voxels.data();
  const float lo = o.lo, hi = o.hi;
  const auto pred = [v, lo, hi](int64_t l) { return v[l] >= lo && v[l] <= hi; };
  const float seed_value = scan.at(o.seed_ijk);
  const std::string window = num(lo) + ":" + num(hi);
  if (!pred(g.linear_index(o.seed_ijk))) {
    int64_t in_window = 0;
    float vmin = std::numeric_limits<float>::infinity(), vmax = -vmin;
    for (float x : scan.voxels) {
      in_window += (x >= lo && x <= hi);
      vmin = std::min(vmin, x);
      vmax = std::max(vmax, x);
    }
    if (in_window == 0) {
      throw InputError("the threshold window " + window + " selects no voxel of the scan (its values run from " +
                       num(vmin) + " to " + num(vmax) + "); choose a window inside that range");
    }
    const std::string side = seed_value > hi ? "above the " + num(hi) + " HU upper threshold"
                                             : "below the " + num(lo) + " HU lower threshold";
    throw InputError("seed " + ijk_text(o.seed_ijk) + " has " + num(seed_value) + " HU, " + side +
                     " (window " + window + "), so it lies outside the navigable region; move the seed into the "
                     "structure or widen the window");
  }
  FloodResult f = detail::flood_component(g, pred, o.connectivity, o.seed_ijk);
  Segmentation s;
  s.voxels_tested = f.voxels_tested;
  f.report.label = 1;
  s.components = {f.report};
  s.selected = {f.report};
  s.regions.push_back(region_from_scan_indices(g, f.linear_indices));
  return s;
}

Segmentation auto_lumen(const ScalarVolume& scan, const AutoLumenOptions& options) {
  check_connectivity(options.choice.connectivity);
  const Geometry& g = scan.geometry;
  const float* v = scan.voxels.data();
  const float air = options.air_max;
  const auto pred = [v, air](int64_t l) { return v[l] <= air; };
  std::vector<ComponentReport> all = detail::label_components(g, pred, options.choice.connectivity);
  if (all.empty()) {
    throw InputError("no air voxel (<= " + num(air) + " HU) in the scan; is it a CT in HU? use --threshold and "
                     "--seed, or --mask, instead of --auto-lumen");
  }
  std::vector<ComponentReport> inside;
  for (const ComponentReport& c : all)
    if (!c.touches_border) inside.push_back(c);
  if (inside.empty()) {
    throw InputError("every air component (<= " + num(air) + " HU) touches the scan border (air around the "
                     "patient), so --auto-lumen found no lumen inside the body; use --threshold LO:HI with --seed "
                     "in the structure instead");
  }
  const std::vector<size_t> keep = choose(inside, options.choice, "the air inside the body");
  Segmentation s = collect(g, pred, options.choice.connectivity, inside, keep, g.voxel_count());
  s.components = std::move(all);  // report the border components too (they are marked)
  return s;
}

}  // namespace skelnav
