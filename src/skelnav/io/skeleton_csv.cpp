// Skeleton as CSV, one row per path point.

#include <fstream>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_exports.hpp"

namespace skelnav {

void write_skeleton_csv(const Skeleton& skeleton, const std::filesystem::path& path) {
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out.precision(10);
    out << "path_id,level,parent,point_index,i,j,k,x_mm,y_mm,z_mm,radius_mm,dfs_mm\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (size_t n = 0; n < p.ijk.size(); ++n) {
        out << p.id << ',' << p.level << ',' << (p.parent ? std::to_string(*p.parent) : "") << ',' << n << ','
            << p.ijk[n][0] << ',' << p.ijk[n][1] << ',' << p.ijk[n][2] << ',' << p.xyz_mm[n].x << ',' << p.xyz_mm[n].y
            << ',' << p.xyz_mm[n].z << ',' << p.radius_mm[n] << ',' << p.dfs_mm[n] << '\n';
      }
    // The links closing the loops the spanning tree cut: path_id -1 - their index, level -1,
    // "parent" the path their first point lies on, no DFS.
    for (size_t l = 0; l < skeleton.links.size(); ++l) {
      const SkeletonLink& link = skeleton.links[l];
      for (size_t n = 0; n < link.ijk.size(); ++n)
        out << -1 - static_cast<int64_t>(l) << ",-1," << link.path_a << ',' << n << ',' << link.ijk[n][0] << ','
            << link.ijk[n][1] << ',' << link.ijk[n][2] << ',' << link.xyz_mm[n].x << ',' << link.xyz_mm[n].y << ','
            << link.xyz_mm[n].z << ',' << link.radius_mm[n] << ",\n";
    }
    if (!out) throw InputError("cannot write " + path.string() + " (disk full or no permission?)");
  });
}

}  // namespace skelnav
