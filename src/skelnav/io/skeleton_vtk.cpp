// Skeleton as VTK legacy polydata (ASCII), readable by ParaView and VTK.

#include <fstream>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_exports.hpp"

namespace skelnav {

void write_skeleton_vtk(const Skeleton& skeleton, const std::filesystem::path& path) {
  size_t points = 0;
  for (const SkeletonPath& p : skeleton.paths) points += p.xyz_mm.size();
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out.precision(10);
    out << "# vtk DataFile Version 3.0\n"
        << "skelnav skeleton (LPS mm): " << skeleton.paths.size() << " paths\n"
        << "ASCII\nDATASET POLYDATA\n"
        << "POINTS " << points << " double\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (const Vec3& v : p.xyz_mm) out << v.x << ' ' << v.y << ' ' << v.z << '\n';
    out << "LINES " << skeleton.paths.size() << ' ' << points + skeleton.paths.size() << '\n';
    size_t next = 0;
    for (const SkeletonPath& p : skeleton.paths) {
      out << p.xyz_mm.size();
      for (size_t i = 0; i < p.xyz_mm.size(); ++i) out << ' ' << next++;
      out << '\n';
    }
    out << "CELL_DATA " << skeleton.paths.size() << "\nSCALARS path_id int 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths) out << p.id << '\n';
    out << "SCALARS level int 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths) out << p.level << '\n';
    out << "POINT_DATA " << points << "\nSCALARS radius_mm double 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (double r : p.radius_mm) out << r << '\n';
    out << "SCALARS dfs_mm double 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (double d : p.dfs_mm) out << d << '\n';
    if (!out) throw InputError("cannot write " + path.string() + " (disk full or no permission?)");
  });
}

}  // namespace skelnav
