#pragma once
// Helpers every test suite shares: where the real scans are, a scratch folder per
// test, and running the skelnav command line.

#include <filesystem>
#include <string>

namespace skelnav::testing {

/// ../shared/data (or $SKELNAV_DATA_DIR); empty path when absent.
std::filesystem::path shared_data_dir();

/// The chest CT DICOM folder or the TotalSegmentator folder; calls GTEST_SKIP-worthy
/// check through has_shared_data().
bool has_shared_data(const std::string& relative);
std::filesystem::path shared_data(const std::string& relative);

/// A fresh empty folder for the running test, removed at the next call of the same test.
std::filesystem::path scratch_dir();

struct CommandResult {
  int exit_status = -1;
  std::string output;  // stdout and stderr together
};

/// A path in single quotes for a shell command line (paths with spaces).
std::string shell_quoted(const std::filesystem::path& path);

/// A file's whole text ("" when it cannot be read).
std::string read_text(const std::filesystem::path& path);

/// Runs `skelnav ARGS` (ARGS already shell-quoted by the caller) and captures its output.
CommandResult run_cli(const std::string& args);

/// run_cli, with `signal_name` (e.g. "INT") sent to the command after `seconds` (coreutils
/// timeout); exit_status is the command's own (128 + the signal when it was killed by it).
CommandResult run_cli_signalled(const std::string& args, const std::string& signal_name, double seconds);

}  // namespace skelnav::testing

/// Skips the current test with a clear message when a shared data set is absent.
#define SKELNAV_REQUIRE_SHARED_DATA(relative)                                                   \
  do {                                                                                          \
    if (!::skelnav::testing::has_shared_data(relative))                                         \
      GTEST_SKIP() << "shared data '" << (relative) << "' not found under "                     \
                   << ::skelnav::testing::shared_data_dir() << " (set SKELNAV_DATA_DIR to use it)"; \
  } while (0)
