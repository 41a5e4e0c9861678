#pragma once
// The fuzz targets' common parts (issue 28; docs/fuzzing.md).
//
// A target is a function over bytes, `int NAME(const uint8_t* data, size_t size)`, that hands
// them to one of our readers, as a file when the reader takes a path (the extension picks
// the format, as for a user). Bad input must end in an InputError (exit 2 for a user): that
// is swallowed. Anything else escapes and is a finding: another exception (exit 1, "internal
// error"), a crash, an abort, a hang (libFuzzer -timeout) or an allocation beyond the limit
// (-malloc_limit_mb / -rss_limit_mb).
//
// The same functions are built twice: as libFuzzer executables (clang, sanitizers; `make
// fuzz`), and into `skelnav-fuzz-replay` (the normal build), which runs the committed
// regression inputs in `make test`.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "skelnav/core/error.hpp"

namespace skelnav::fuzz {

/// A folder of this process's own, emptied first: the input's files are written there.
std::filesystem::path fresh_scratch_dir();

/// Writes bytes to `dir / name` and returns the path.
std::filesystem::path write_file(const std::filesystem::path& dir, const std::string& name, std::string_view bytes);

/// A two-file input (a detached header and its data file): the bytes before the first
/// kDataSeparator are the header, the rest its data (empty when there is no separator).
inline constexpr std::string_view kDataSeparator{"\n\x01SKELNAV-DATA\x01\n", 16};
std::pair<std::string_view, std::string_view> split_header_and_data(const uint8_t* data, size_t size);

/// The value after `key` on a header line ("data file: x.raw" -> "x.raw"), when it is a
/// plain file name (no folder): where a detached header says its data are.
std::string data_file_named_in(std::string_view header, std::string_view key, char separator);

/// True when SKELNAV_FUZZ_SHOW_REFUSALS is set: guarded() then prints each refusal's message
/// (to read the messages a corpus gets, or to check that a seed is read, not refused).
bool show_refusals();

/// Runs the reader; a clean refusal (InputError) counts as handled.
template <class Fn>
int guarded(Fn&& read) {
  try {
    read();
  } catch (const InputError& e) {
    if (show_refusals()) std::fprintf(stderr, "  refused: %s\n", e.what());
  }
  return 0;
}

}  // namespace skelnav::fuzz

// Defines libFuzzer's entry point for one target in its own executable (not in the replay).
#ifdef SKELNAV_FUZZ_ENTRY_POINT
#define SKELNAV_FUZZ_ENTRY(name) \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { return skelnav::fuzz::name(data, size); }
#else
#define SKELNAV_FUZZ_ENTRY(name)
#endif
