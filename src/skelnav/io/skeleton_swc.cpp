// Skeleton as SWC: a tree rooted at the source, each branch hanging off the point
// of its parent path where it attaches.

#include <fstream>
#include <map>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/skeleton_exports.hpp"

namespace skelnav {

void write_skeleton_swc(const Skeleton& skeleton, const std::filesystem::path& path) {
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream out(temporary);
    out.precision(10);
    out << "# skelnav skeleton, coordinates in LPS mm; type = 5 + level\n"
        << "# id type x y z radius parent\n";
    // SWC id of each (path id, point index); ids are 1-based and parents come first.
    std::map<std::pair<int, int64_t>, int64_t> swc_id;
    int64_t next = 1;
    auto emit = [&](const SkeletonPath& p, int64_t i, int64_t parent) {
      const Vec3& v = p.xyz_mm[static_cast<size_t>(i)];
      out << next << ' ' << 5 + p.level << ' ' << v.x << ' ' << v.y << ' ' << v.z << ' '
          << p.radius_mm[static_cast<size_t>(i)] << ' ' << parent << '\n';
      swc_id[{p.id, i}] = next;
      return next++;
    };
    // Paths are stored parents first: the main path from E to S, branches tip -> attachment.
    for (const SkeletonPath& p : skeleton.paths) {
      const int64_t n = static_cast<int64_t>(p.xyz_mm.size());
      if (!p.parent) {
        int64_t parent = -1;
        for (int64_t i = n - 1; i >= 0; --i) parent = emit(p, i, parent);  // from S outward
        continue;
      }
      // The last point is the attachment itself, already written with the parent path.
      int64_t parent = swc_id.at({*p.parent, *p.parent_index});
      for (int64_t i = n - 2; i >= 0; --i) parent = emit(p, i, parent);
    }
    if (!out) throw InputError("cannot write " + path.string() + " (disk full or no permission?)");
  });
}

}  // namespace skelnav
