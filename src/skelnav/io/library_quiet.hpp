#pragma once
// ITK and GDCM print warnings of their own to the terminal ("WARNING: In ./Modules/IO/...,
// line 100 ... (0x55...)"), with source paths and pointer addresses a user can do nothing
// with. Every reader calls silence_library_warnings() first: the libraries' warnings and
// error traces are dropped. What they warn about is checked by our readers and said in our
// words (a cut file, a missing series), or does not matter to a scan we read.
// Thread safety: any thread may call it, any number of times (the first call does it).

namespace skelnav::detail {

void silence_library_warnings();

}  // namespace skelnav::detail
