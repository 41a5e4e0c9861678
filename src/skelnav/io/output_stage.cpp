#include "skelnav/io/output_stage.hpp"

#include <fcntl.h>
#include <stdio.h>  // renameat2 (glibc >= 2.28)
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>  // mkdtemp
#include <cstring>
#include <system_error>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace fs = std::filesystem;
namespace {

// Moves `from` to `to` unless `to` exists; false (errno EEXIST) when it does.
bool move_no_replace(const fs::path& from, const fs::path& to) {
  if (renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS) return false;
  // A file system without RENAME_NOREPLACE: link() fails on an existing name just as atomically.
  if (link(from.c_str(), to.c_str()) != 0) return false;
  unlink(from.c_str());
  return true;
}

std::string system_reason(int error) { return std::strerror(error); }

}  // namespace

OutputStage::OutputStage(bool replace_existing) : replace_existing_(replace_existing) {}

OutputStage::~OutputStage() {
  if (!published_) discard();
}

const OutputStage::Folder& OutputStage::folder_for(const fs::path& destination_folder) {
  for (const Folder& f : folders_)
    if (f.destination == destination_folder) return f;
  // A fresh name of our own (mkdtemp creates it atomically): runs and stages never share one.
  std::string name = (destination_folder / ".skelnav-stage-XXXXXX").string();
  if (!mkdtemp(name.data()))
    throw InputError("cannot write into folder " + destination_folder.string() + ": " + system_reason(errno) +
                     "; check that it exists, that you may write there and that the disk has room");
  const fs::path staging = name;
  folders_.push_back({destination_folder, staging});
  return folders_.back();
}

fs::path OutputStage::stage(const fs::path& destination) {
  const fs::path folder = destination.has_parent_path() ? destination.parent_path() : fs::path(".");
  return folder_for(folder).staging / destination.filename();
}

std::vector<fs::path> OutputStage::publish() {
  std::vector<std::pair<fs::path, fs::path>> moves;  // staged file -> destination
  for (const Folder& f : folders_) {
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(f.staging)) files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) moves.emplace_back(file, f.destination / file.filename());
  }
  std::vector<fs::path> done;
  for (const auto& [from, to] : moves) {
    const bool moved = replace_existing_ ? std::rename(from.c_str(), to.c_str()) == 0 : move_no_replace(from, to);
    if (!moved) {
      const int error = errno;
      // Take back what this publish had already put in place (ours alone: nothing was replaced).
      if (!replace_existing_)
        for (const fs::path& p : done) unlink(p.c_str());
      discard();
      published_ = true;
      if (error == EEXIST)
        throw InputError("output " + to.string() + " exists (another run may have written it meanwhile); nothing "
                         "was written: give another name, or --force to replace it");
      throw InputError("cannot write " + to.string() + ": " + system_reason(error) +
                       "; check the folder's permissions and free space");
    }
    done.push_back(to);
  }
  discard();
  published_ = true;
  return done;
}

void OutputStage::discard() noexcept {
  for (const Folder& f : folders_) {
    std::error_code ignored;
    fs::remove_all(f.staging, ignored);
  }
  folders_.clear();
}

}  // namespace skelnav
