#include "skelnav/io/skeleton_checks.hpp"

#include <cmath>
#include <cstdlib>
#include <string>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

std::string ijk_text(const Index3& v) {
  return "(" + std::to_string(v[0]) + "," + std::to_string(v[1]) + "," + std::to_string(v[2]) + ")";
}

bool finite(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void require_grid(const Geometry& g) {
  double voxels = 1;
  for (int64_t d : g.dims) {
    if (d < 1) throw InputError("\"volume\".\"dims\" must be 3 whole numbers >= 1");
    voxels *= static_cast<double>(d);
  }
  if (voxels > std::ldexp(1.0, 40)) throw InputError("\"volume\".\"dims\" describe more than 2^40 voxels");
  const Vec3& s = g.spacing_mm;
  if (!finite(s) || !(s.x > 0 && s.y > 0 && s.z > 0))
    throw InputError("\"volume\".\"spacing\" must be 3 finite numbers > 0 (mm)");
  if (!finite(g.origin_mm)) throw InputError("\"volume\".\"origin\" must be 3 finite numbers (mm)");
  const auto& d = g.direction;
  for (double x : d)
    if (!std::isfinite(x)) throw InputError("\"volume\".\"direction\" must hold 9 finite numbers");
  const double det = d[0] * (d[4] * d[8] - d[5] * d[7]) - d[1] * (d[3] * d[8] - d[5] * d[6]) +
                     d[2] * (d[3] * d[7] - d[4] * d[6]);
  if (!(std::abs(std::abs(det) - 1) < 1e-3))
    throw InputError("\"volume\".\"direction\" is not a rotation or reflection (determinant " + std::to_string(det) + ")");
}

bool inside(const Geometry& g, const Index3& v) {
  for (int a = 0; a < 3; ++a)
    if (v[a] < 0 || v[a] >= g.dims[a]) return false;
  return true;
}

bool neighbours26(const Index3& a, const Index3& b) {
  int64_t largest = 0;
  for (int i = 0; i < 3; ++i) largest = std::max(largest, std::abs(a[i] - b[i]));
  return largest == 1;
}

// Points inside the grid and each a 26-neighbour of the one before; `what` names the polyline.
void require_chain(const Geometry& g, const std::vector<Index3>& ijk, const std::string& what) {
  for (size_t i = 0; i < ijk.size(); ++i) {
    if (!inside(g, ijk[i]))
      throw InputError(what + " point " + std::to_string(i) + " ijk " + ijk_text(ijk[i]) + " lies outside the grid");
    if (i > 0 && !neighbours26(ijk[i - 1], ijk[i]))
      throw InputError(what + " points " + std::to_string(i - 1) + " and " + std::to_string(i) + " (" +
                       ijk_text(ijk[i - 1]) + ", " + ijk_text(ijk[i]) + ") are not neighbouring voxels");
  }
}

void require_measures(const std::vector<double>& values, const std::string& field, const std::string& what) {
  for (size_t i = 0; i < values.size(); ++i)
    if (!(std::isfinite(values[i]) && values[i] >= 0))
      throw InputError(what + " point " + std::to_string(i) + " has " + field + " " + std::to_string(values[i]) +
                       "; it must be finite and not negative");
}

}  // namespace

void require_consistent_skeleton(const Skeleton& s) {
  const Geometry& g = s.volume;
  require_grid(g);
  if (!inside(g, s.source_ijk)) throw InputError("\"source_ijk\" " + ijk_text(s.source_ijk) + " lies outside the grid");
  if (!inside(g, s.end_ijk)) throw InputError("\"end_ijk\" " + ijk_text(s.end_ijk) + " lies outside the grid");
  if (s.paths.empty()) throw InputError("it holds no path");
  for (size_t i = 0; i < s.paths.size(); ++i) {
    const SkeletonPath& p = s.paths[i];
    const std::string what = "path " + std::to_string(i);
    if (p.id != static_cast<int>(i)) throw InputError(what + " has id " + std::to_string(p.id) + "; ids must be 0, 1, 2, ... in order");
    require_chain(g, p.ijk, what);
    require_measures(p.radius_mm, "radius_mm", what);
    require_measures(p.dfs_mm, "dfs_mm", what);
    if (i == 0) {
      if (p.level != 0 || p.parent || p.parent_index)
        throw InputError("path 0 must be the centerline: level 0, parent and parent_index null");
      continue;
    }
    if (!p.parent || !p.parent_index) throw InputError(what + " is a branch without parent or parent_index");
    const int parent = *p.parent;
    if (parent < 0 || parent >= static_cast<int>(i))
      throw InputError(what + " names parent " + std::to_string(parent) + "; a branch's parent is an earlier path");
    const SkeletonPath& q = s.paths[static_cast<size_t>(parent)];
    const int64_t at = *p.parent_index;
    if (at < 0 || at >= static_cast<int64_t>(q.ijk.size()))
      throw InputError(what + " has parent_index " + std::to_string(at) + ", outside its parent's " +
                       std::to_string(q.ijk.size()) + " points");
    if (p.level != q.level + 1)
      throw InputError(what + " has level " + std::to_string(p.level) + "; its parent's level + 1 is " +
                       std::to_string(q.level + 1));
    if (p.ijk.back() != q.ijk[static_cast<size_t>(at)])
      throw InputError(what + " does not end at point " + std::to_string(at) + " of its parent path " +
                       std::to_string(parent));
  }
  for (size_t l = 0; l < s.links.size(); ++l) {
    const SkeletonLink& k = s.links[l];
    const std::string what = "link " + std::to_string(l);
    require_chain(g, k.ijk, what);
    require_measures(k.radius_mm, "radius_mm", what);
  }
}

}  // namespace skelnav
