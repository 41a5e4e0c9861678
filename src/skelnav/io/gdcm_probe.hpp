#pragma once
// GDCM asserts (aborts the process) on some damaged files rather than failing (issue 28: the
// length walk and the JPEG header check guard the cases found so far). So GDCM's image reader
// first runs on a file in a child process (fork): if that child aborts, the file is refused in
// our words, and GDCM's message (a source path and an assertion) is not shown.
// - require_gdcm_survives: one file, before ITK parses it (a file a user names; the first and
//   last slice of a series, whose headers give the series' geometry);
// - GdcmSeriesProbe: every slice of a series, read by one child in order while the caller
//   decodes them, each slice confirmed before the caller's GDCM parses it.
// Cost: a fork, and one more parse of each file without decoding it (`skelnav info` on the chest
// CT: 0.69 s with and without it; on its JPEG 2000 copy 5.16 s against 5.10 s). When no process
// can be forked, the reads go on unguarded.

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

namespace skelnav::detail {

/// Throws InputError naming the file when GDCM's image reader aborts (or crashes) on it. A file
/// GDCM merely fails to read passes: the caller's own read then says what is wrong.
void require_gdcm_survives(const std::filesystem::path& file);

class GdcmSeriesProbe {
 public:
  /// Starts the child, which reads `files` in order.
  explicit GdcmSeriesProbe(std::vector<std::string> files);
  /// Stops the child if it is still reading.
  ~GdcmSeriesProbe();
  GdcmSeriesProbe(const GdcmSeriesProbe&) = delete;
  GdcmSeriesProbe& operator=(const GdcmSeriesProbe&) = delete;

  /// Waits until the child has read file `f` (any thread may call it); throws InputError naming
  /// the file GDCM aborted on when the child died before it got past file f.
  void require_survived(size_t f);

 private:
  std::vector<std::string> files_;
  pid_t child_ = -1;
  int from_child_ = -1;  // one byte per file the child has read
  std::mutex mutex_;
  size_t survived_ = 0;  // files the child has read
  bool ended_ = false;   // the child is gone
  bool crashed_ = false;
};

}  // namespace skelnav::detail
