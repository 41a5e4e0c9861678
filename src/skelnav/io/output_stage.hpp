#pragma once
// A command's outputs, all or none, and never over a file that appeared meanwhile (issue 28).
//
// Every output is written into a staging folder beside its destination
// (FOLDER/.skelnav-stage-XXXXXX/, a fresh name), under its final name, by the usual writers (which may add
// files of their own there: the data file of a detached .nhdr/.mhd header). publish() then
// moves every file staged into its folder:
//   - without `replace_existing`, with renameat2(RENAME_NOREPLACE) (or link + unlink where the
//     file system lacks it): a file that exists at that moment, also one another run
//     created after this one checked, is never replaced. The publish stops, takes back the
//     files it had moved, and throws an InputError naming the file;
//   - with it (--force), with rename(): the old file is replaced atomically.
// An OutputStage destroyed unpublished (an exception, a late failure, a cancel) removes
// everything staged. Not thread safe; one per command run.

#include <filesystem>
#include <string>
#include <vector>

namespace skelnav {

class OutputStage {
 public:
  explicit OutputStage(bool replace_existing);
  ~OutputStage();
  OutputStage(const OutputStage&) = delete;
  OutputStage& operator=(const OutputStage&) = delete;

  /// The path to write `destination` at: the same file name in the staging folder of its
  /// folder (created on first use). InputError when that folder cannot be created.
  std::filesystem::path stage(const std::filesystem::path& destination);

  /// Moves every staged file to its destination folder (see above), then removes the
  /// staging folders. Returns the destinations, in staging order.
  std::vector<std::filesystem::path> publish();

 private:
  struct Folder {
    std::filesystem::path destination;  // where the files go
    std::filesystem::path staging;      // where they are written
  };
  const Folder& folder_for(const std::filesystem::path& destination_folder);
  void discard() noexcept;

  bool replace_existing_;
  bool published_ = false;
  std::vector<Folder> folders_;
};

}  // namespace skelnav
