#pragma once
// Parsing one of our JSON documents (skeletons, poses, camera scripts and parameters,
// transfer functions, findings) from text a user gave us, which may be anything.
//
// What nlohmann::json alone lets through, and these refuse with an InputError instead:
//   - nesting deeper than kMaxJsonDepth: none of our formats nests beyond about 6 levels,
//     and the code that walks a parsed value (dump, copies) recurses once per level, so a
//     document 100,000 levels deep would overflow the stack;
//   - numbers out of double's range (1e999), which nlohmann reports as out_of_range, an
//     exception the readers did not expect (exit 1, "internal error");
//   - text that is not JSON, or has more after the value.
// Cost: one pass over the text; memory: the parsed value.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace skelnav {

inline constexpr int kMaxJsonDepth = 64;

/// The JSON value of `text`. `what` names the document in messages, e.g. "camera script" or
/// a file's path; `hint` (may be empty) says what to do, e.g. "write one with `skelnav ...`".
nlohmann::json parse_json_document(std::string_view text, const std::string& what, const std::string& hint = {});

/// The whole text of the file at `path`, which must be a regular file (a FIFO or device would
/// block or never end); InputError naming `kind` ("camera script") otherwise.
std::string read_text_file(const std::filesystem::path& path, const std::string& kind);

/// The JSON value of the file at `path`: a regular file (a FIFO or device would block or never
/// end), read whole, then parse_json_document. `kind` names it, e.g. "skeleton file".
nlohmann::json read_json_file(const std::filesystem::path& path, const std::string& kind, const std::string& hint = {});

/// A whole number of a document: an integer, or a float with an integral value, within
/// +-2^53 (so no cast overflows); else InputError naming `field`.
int64_t json_integer(const nlohmann::json& value, const std::string& field);

/// nlohmann's message without its "[json.exception.type_error.302] " prefix, for our messages.
std::string json_error_text(const nlohmann::json::exception& e);

/// Text of a JSON value for a message, cut to about `max_chars` characters.
std::string json_excerpt(const nlohmann::json& value, size_t max_chars = 60);

}  // namespace skelnav
