#include "skelnav/core/json_document.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

using json = nlohmann::json;

std::string with_hint(const std::string& message, const std::string& hint) {
  return hint.empty() ? message : message + "; " + hint;
}

}  // namespace

std::string json_error_text(const json::exception& e) {
  const std::string text = e.what();
  const size_t close = text.find("] ");
  return close == std::string::npos ? text : text.substr(close + 2);
}

json parse_json_document(std::string_view text, const std::string& what, const std::string& hint) {
  // The callback sees the depth of every value as it starts: refuse before going deeper.
  const json::parser_callback_t limit_depth = [&](int depth, json::parse_event_t event, json&) {
    if ((event == json::parse_event_t::object_start || event == json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth)
      throw InputError(with_hint(what + " nests JSON deeper than " + std::to_string(kMaxJsonDepth) +
                                     " levels, which no skelnav file does",
                                 hint));
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), limit_depth);
  } catch (const json::out_of_range& e) {
    throw InputError(with_hint(what + " holds a number out of range (" + json_error_text(e) + ")", hint));
  } catch (const json::exception& e) {
    throw InputError(with_hint(what + " is not valid JSON: " + json_error_text(e), hint));
  }
}

std::string read_text_file(const std::filesystem::path& path, const std::string& kind) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status))
    throw InputError("cannot open " + kind + " " + path.string() + ": no such file; check the path");
  if (!std::filesystem::is_regular_file(status))
    throw InputError(kind + " " + path.string() + " is not a regular file (a folder, FIFO or device); give a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open " + kind + " " + path.string() + ": check its permissions");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError("cannot read " + kind + " " + path.string() + ": a read error");
  return std::move(text).str();
}

json read_json_file(const std::filesystem::path& path, const std::string& kind, const std::string& hint) {
  return parse_json_document(read_text_file(path, kind), kind + " " + path.string(), hint);
}

int64_t json_integer(const json& value, const std::string& field) {
  constexpr double kLimit = 9007199254740992.0;  // 2^53
  double x = 0;
  if (value.is_number_unsigned()) x = static_cast<double>(value.get<uint64_t>());
  else if (value.is_number_integer()) x = static_cast<double>(value.get<int64_t>());
  else if (value.is_number_float()) x = value.get<double>();
  else throw InputError(field + " must be a whole number, not " + json_excerpt(value));
  if (!(std::abs(x) <= kLimit) || std::floor(x) != x)
    throw InputError(field + " must be a whole number within +-2^53, not " + json_excerpt(value));
  return static_cast<int64_t>(x);
}

std::string json_excerpt(const json& value, size_t max_chars) {
  std::string text = value.dump();
  if (text.size() > max_chars) text = text.substr(0, max_chars) + "...";
  return text;
}

}  // namespace skelnav
