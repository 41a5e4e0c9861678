#include "skelnav/io/volume_slab_writer.hpp"

#include "skelnav/io/metaimage_slab_writer.hpp"
#include "skelnav/io/nifti_slab_writer.hpp"
#include "skelnav/io/nrrd_slab_writer.hpp"

namespace skelnav {

bool write_volume_slabs(const std::filesystem::path& path, const Geometry& g, StoredType type, const SlabFiller& fill,
                        const WriteOptions& options) {
  if (writes_nrrd_slabs(path)) write_nrrd_slabs(path, g, type, fill, options);
  else if (writes_nifti_slabs(path, g)) write_nifti_slabs(path, g, type, fill, options);
  else if (writes_metaimage_slabs(path)) write_metaimage_slabs(path, g, type, fill, options);
  else return false;
  return true;
}

}  // namespace skelnav
