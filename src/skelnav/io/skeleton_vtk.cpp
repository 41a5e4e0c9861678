// Skeleton as VTK legacy polydata (ASCII), readable by ParaView and VTK.

#include <fstream>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_exports.hpp"

namespace skelnav {

void write_skeleton_vtk(const Skeleton& skeleton, const std::filesystem::path& path) {
  size_t points = 0;
  for (const SkeletonPath& p : skeleton.paths) points += p.xyz_mm.size();
  for (const SkeletonLink& l : skeleton.links) points += l.xyz_mm.size();
  const size_t cells = skeleton.paths.size() + skeleton.links.size();
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out.precision(10);
    out << "# vtk DataFile Version 3.0\n"
        << "skelnav skeleton (LPS mm): " << skeleton.paths.size() << " paths, " << skeleton.links.size() << " links\n"
        << "ASCII\nDATASET POLYDATA\n"
        << "POINTS " << points << " double\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (const Vec3& v : p.xyz_mm) out << v.x << ' ' << v.y << ' ' << v.z << '\n';
    for (const SkeletonLink& l : skeleton.links)
      for (const Vec3& v : l.xyz_mm) out << v.x << ' ' << v.y << ' ' << v.z << '\n';
    out << "LINES " << cells << ' ' << points + cells << '\n';
    size_t next = 0;
    const auto line = [&](size_t n) {
      out << n;
      for (size_t i = 0; i < n; ++i) out << ' ' << next++;
      out << '\n';
    };
    for (const SkeletonPath& p : skeleton.paths) line(p.xyz_mm.size());
    for (const SkeletonLink& l : skeleton.links) line(l.xyz_mm.size());
    // Links (the loops the spanning tree cut) are the cells after the paths: path_id -1 - their
    // index, level -1.
    out << "CELL_DATA " << cells << "\nSCALARS path_id int 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths) out << p.id << '\n';
    for (size_t i = 0; i < skeleton.links.size(); ++i) out << -1 - static_cast<int64_t>(i) << '\n';
    out << "SCALARS level int 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths) out << p.level << '\n';
    for (size_t i = 0; i < skeleton.links.size(); ++i) out << -1 << '\n';
    out << "POINT_DATA " << points << "\nSCALARS radius_mm double 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (double r : p.radius_mm) out << r << '\n';
    for (const SkeletonLink& l : skeleton.links)
      for (double r : l.radius_mm) out << r << '\n';
    out << "SCALARS dfs_mm double 1\nLOOKUP_TABLE default\n";
    for (const SkeletonPath& p : skeleton.paths)
      for (double d : p.dfs_mm) out << d << '\n';
    for (const SkeletonLink& l : skeleton.links)  // (a link has no distance from source of its own)
      for (size_t i = 0; i < l.xyz_mm.size(); ++i) out << -1 << '\n';
    if (!out) throw InputError("cannot write " + path.string() + " (disk full or no permission?)");
  });
}

}  // namespace skelnav
