#include "skelnav/segment/navigable_region.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <set>
#include <type_traits>

#include "skelnav/core/error.hpp"
#include "skelnav/segment/components_impl.hpp"
#include "skelnav/segment/slab_components.hpp"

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

// The first 17 distinct values of a mask (NaN left out), for throw_empty_mask to list.
template <class T>
struct PresentValues {
  std::set<T> values;
  template <class U>
  void add(const U* v, int64_t n) {
    for (int64_t i = 0; i < n && values.size() <= 16; ++i) {
      if constexpr (std::is_floating_point_v<U>)
        if (std::isnan(v[i])) continue;
      if (i > 0 && v[i] == v[i - 1]) continue;  // (a mask is long stretches of one value)
      values.insert(static_cast<T>(v[i]));
    }
  }
};

template <class T>
[[noreturn]] void throw_empty_mask(const std::set<T>& present, const MaskOptions& options) {
  if (!options.label) {
    throw InputError(options.name + " has no nonzero voxel, so the region would be empty; check that it is the "
                     "right mask (or use --threshold/--seed or --auto-lumen)");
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
[[noreturn]] void throw_empty_mask(const Volume<T>& mask, const MaskOptions& options) {
  PresentValues<T> present;
  if (options.label) present.add(mask.voxels.data(), static_cast<int64_t>(mask.voxels.size()));
  throw_empty_mask(present.values, options);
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

// ---------------------------------------------------------------- a mask slab by slab

struct MaskRegionSlabs::State {
  SlabComponents components;
  std::vector<uint8_t> selected;  // one slab's selection
  PresentValues<float> floats;
  PresentValues<int64_t> labels;
  bool integer = false;
  int64_t voxels = 0;
  State(const Geometry& g, int connectivity) : components(g, connectivity) {}
};

MaskRegionSlabs::MaskRegionSlabs(const Geometry& mask_grid, const MaskOptions& options)
    : grid_(mask_grid), options_(options) {
  check_connectivity(options.choice.connectivity);
  state_ = std::make_unique<State>(mask_grid, options.choice.connectivity);
}

MaskRegionSlabs::~MaskRegionSlabs() = default;

namespace {

// The selection of region_of_mask: != 0 (NaN counts as 0), or == label (a float mask compares
// the label as a float, as its values were read).
// Integers of 8 and 16 bits (a mask tested on its stored values) compare exactly, as int64
// labels do: the same as through floats, which hold them exactly.
template <class T>
void select(const T* v, int64_t n, const std::optional<int64_t>& label, uint8_t* out) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, int64_t>) {
    if (label) {
      const int64_t l = *label;
      for (int64_t i = 0; i < n; ++i) out[i] = static_cast<int64_t>(v[i]) == l;
    } else {
      for (int64_t i = 0; i < n; ++i) out[i] = v[i] != 0;
    }
  } else if (label) {
    const T l = static_cast<T>(*label);
    for (int64_t i = 0; i < n; ++i) out[i] = v[i] == l;
  } else {
    for (int64_t i = 0; i < n; ++i) out[i] = !is_unset(v[i]);
  }
}

}  // namespace

template <class T>
void MaskRegionSlabs::add(int64_t k0, int64_t slices, const T* values) {
  const int64_t n = slices * grid_.dims[0] * grid_.dims[1];
  state_->selected.resize(static_cast<size_t>(n));
  select(values, n, options_.label, state_->selected.data());
  state_->components.add_slab(k0, slices, state_->selected.data());
  if (options_.label) {
    if constexpr (std::is_same_v<T, float>) state_->floats.add(values, n);
    else state_->labels.add(values, n);
  }
  state_->integer = !std::is_same_v<T, float>;
  state_->voxels += n;
}

void MaskRegionSlabs::add_slab(int64_t k0, int64_t slices, const float* values) { add(k0, slices, values); }
void MaskRegionSlabs::add_slab(int64_t k0, int64_t slices, const int64_t* values) { add(k0, slices, values); }
void MaskRegionSlabs::add_slab(int64_t k0, int64_t slices, const uint8_t* values) { add(k0, slices, values); }
void MaskRegionSlabs::add_slab(int64_t k0, int64_t slices, const int8_t* values) { add(k0, slices, values); }
void MaskRegionSlabs::add_slab(int64_t k0, int64_t slices, const uint16_t* values) { add(k0, slices, values); }
void MaskRegionSlabs::add_slab(int64_t k0, int64_t slices, const int16_t* values) { add(k0, slices, values); }

Segmentation MaskRegionSlabs::finish() {
  std::vector<ComponentReport> all = state_->components.components();
  if (all.empty()) {
    if (state_->integer) throw_empty_mask(state_->labels.values, options_);
    throw_empty_mask(state_->floats.values, options_);
  }
  Segmentation s;
  s.voxels_tested = state_->voxels;
  for (size_t i : choose(all, options_.choice, options_.name)) {
    s.regions.push_back(state_->components.region_of(all[i]));
    s.selected.push_back(all[i]);
  }
  s.components = std::move(all);
  return s;
}

int64_t MaskRegionSlabs::memory_bytes() const {
  return state_->components.memory_bytes() + static_cast<int64_t>(state_->selected.capacity());
}

// ---------------------------------------------------------------- seeds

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

namespace {

void check_seed_options(const Geometry& g, const SeedOptions& o) {
  check_connectivity(o.connectivity);
  if (!(o.lo <= o.hi)) {
    throw InputError("threshold window " + num(o.lo) + ":" + num(o.hi) + " is empty; give LO:HI with LO <= HI");
  }
  if (!g.contains(o.seed_ijk)) {
    throw InputError("seed " + ijk_text(o.seed_ijk) + " lies outside the volume (dims " + dims_text(g.dims) +
                     "; voxel indices run from 0 to dims-1); give a voxel inside the scan");
  }
}

// What the window selects besides the seed, for the message when the seed is outside it.
struct WindowTally {
  int64_t in_window = 0;
  float vmin = std::numeric_limits<float>::infinity(), vmax = -std::numeric_limits<float>::infinity();
  void add(const float* v, int64_t n, float lo, float hi) {
    for (int64_t i = 0; i < n; ++i) {
      in_window += (v[i] >= lo && v[i] <= hi);
      vmin = std::min(vmin, v[i]);
      vmax = std::max(vmax, v[i]);
    }
  }
};

[[noreturn]] void throw_seed_outside_window(const SeedOptions& o, float seed_value, const WindowTally& t) {
  const std::string window = num(o.lo) + ":" + num(o.hi);
  if (t.in_window == 0) {
    throw InputError("the threshold window " + window + " selects no voxel of the scan (its values run from " +
                     num(t.vmin) + " to " + num(t.vmax) + "); choose a window inside that range");
  }
  const std::string side = seed_value > o.hi ? "above the " + num(o.hi) + " HU upper threshold"
                                             : "below the " + num(o.lo) + " HU lower threshold";
  throw InputError("seed " + ijk_text(o.seed_ijk) + " has " + num(seed_value) + " HU, " + side + " (window " +
                   window + "), so it lies outside the navigable region; move the seed into the structure or "
                   "widen the window");
}

// Auto-lumen's candidates (the air components not touching the border) and the chosen ones.
struct AirChoice {
  std::vector<ComponentReport> inside;
  std::vector<size_t> keep;  // into inside
};

AirChoice choose_air(const std::vector<ComponentReport>& all, const AutoLumenOptions& options) {
  const float air = options.air_max;
  if (all.empty()) {
    throw InputError("no air voxel (<= " + num(air) + " HU) in the scan; is it a CT in HU? use --threshold and "
                     "--seed, or --mask, instead of --auto-lumen");
  }
  AirChoice c;
  for (const ComponentReport& r : all)
    if (!r.touches_border) c.inside.push_back(r);
  if (c.inside.empty()) {
    throw InputError("every air component (<= " + num(air) + " HU) touches the scan border (air around the "
                     "patient), so --auto-lumen found no lumen inside the body; use --threshold LO:HI with --seed "
                     "in the structure instead");
  }
  c.keep = choose(c.inside, options.choice, "the air inside the body");
  return c;
}

}  // namespace

Segmentation region_from_seed(const ScalarVolume& scan, const SeedOptions& o) {
  const Geometry& g = scan.geometry;
  check_seed_options(g, o);
  const float* v = scan.voxels.data();
  const float lo = o.lo, hi = o.hi;
  const auto pred = [v, lo, hi](int64_t l) { return v[l] >= lo && v[l] <= hi; };
  if (!pred(g.linear_index(o.seed_ijk))) {
    WindowTally t;
    t.add(v, static_cast<int64_t>(scan.voxels.size()), lo, hi);
    throw_seed_outside_window(o, scan.at(o.seed_ijk), t);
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
  const AirChoice c = choose_air(all, options);
  Segmentation s = collect(g, pred, options.choice.connectivity, c.inside, c.keep, g.voxel_count());
  s.components = std::move(all);  // report the border components too (they are marked)
  return s;
}

// ---------------------------------------------------------------- a scan slab by slab

struct ScanRegionSlabs::State {
  SlabComponents components;
  std::vector<uint8_t> selected;
  WindowTally tally;
  float seed_value = 0;
  bool finite = true;
  int64_t voxels = 0;
  State(const Geometry& g, int connectivity) : components(g, connectivity) {}
};

ScanRegionSlabs::ScanRegionSlabs(const Geometry& scan, const SeedOptions& seed) : grid_(scan), seed_(seed) {
  check_seed_options(scan, seed);
  state_ = std::make_unique<State>(scan, seed.connectivity);
}

ScanRegionSlabs::ScanRegionSlabs(const Geometry& scan, const AutoLumenOptions& options)
    : grid_(scan), air_(options) {
  check_connectivity(options.choice.connectivity);
  state_ = std::make_unique<State>(scan, options.choice.connectivity);
}

ScanRegionSlabs::~ScanRegionSlabs() = default;

void ScanRegionSlabs::add_slab(int64_t k0, int64_t slices, const float* v) {
  const int64_t slice = grid_.dims[0] * grid_.dims[1], n = slices * slice;
  State& st = *state_;
  st.selected.resize(static_cast<size_t>(n));
  uint8_t* out = st.selected.data();
  bool finite = true;
  if (seed_) {
    const float lo = seed_->lo, hi = seed_->hi;
    for (int64_t i = 0; i < n; ++i) {
      out[i] = v[i] >= lo && v[i] <= hi;
      finite = finite && std::isfinite(v[i]);
    }
    st.tally.add(v, n, lo, hi);
    const Index3& q = seed_->seed_ijk;
    if (q[2] >= k0 && q[2] < k0 + slices) st.seed_value = v[grid_.linear_index(q) - k0 * slice];
  } else {
    const float air = air_->air_max;
    for (int64_t i = 0; i < n; ++i) {
      out[i] = v[i] <= air;
      finite = finite && std::isfinite(v[i]);
    }
  }
  st.finite = st.finite && finite;
  st.components.add_slab(k0, slices, out);
  st.voxels += n;
}

std::optional<Segmentation> ScanRegionSlabs::finish() {
  State& st = *state_;
  if (!st.finite) return std::nullopt;
  std::vector<ComponentReport> all = st.components.components();
  Segmentation s;
  s.voxels_tested = st.voxels;
  if (seed_) {
    const int64_t label = st.components.label_at(seed_->seed_ijk);
    if (label == 0) throw_seed_outside_window(*seed_, st.seed_value, st.tally);
    // As region_from_seed reports it: label 1, first voxel the seed.
    ComponentReport r = all[static_cast<size_t>(label - 1)];
    s.regions.push_back(st.components.region_of(r));
    r.label = 1;
    r.first_ijk = seed_->seed_ijk;
    s.components = {r};
    s.selected = {r};
    return s;
  }
  const AirChoice c = choose_air(all, *air_);
  for (size_t i : c.keep) {
    s.regions.push_back(st.components.region_of(c.inside[i]));
    s.selected.push_back(c.inside[i]);
  }
  s.components = std::move(all);
  return s;
}

}  // namespace skelnav
