// Writing the truth JSON file (its own object file: only callers of
// write_phantom_truth_json need skelnav_io, for write_file_atomically).

#include <fstream>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav {

namespace {

void write_text_atomically(const std::string& text, const std::filesystem::path& path) {
  write_file_atomically(path, [&](const std::filesystem::path& temporary) {
    std::ofstream f(temporary, std::ios::binary);
    if (!f) throw InputError("cannot write " + path.string() + ": the folder is not writable");
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    if (!f) throw InputError("cannot write " + path.string() + " (disk full?)");
  });
}

}  // namespace

void write_phantom_truth_json(const Phantom& phantom, const std::filesystem::path& path) {
  write_text_atomically(phantom_truth_json(phantom), path);
}

void write_phantom_truth_json(const PhantomLayout& layout, int64_t lumen_voxels, const std::filesystem::path& path) {
  write_text_atomically(phantom_truth_json(layout, lumen_voxels), path);
}

}  // namespace skelnav
