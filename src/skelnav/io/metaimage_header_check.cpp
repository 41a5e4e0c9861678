#include "skelnav/io/metaimage_header_check.hpp"

#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

constexpr size_t kMaxHeaderBytes = 64 * 1024;
constexpr size_t kMaxLineChars = 250;  // MetaIO's buffers hold 255
constexpr int kMaxDims = 10;

std::string trimmed(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// Whole numbers separated by blanks; false when any is not one.
bool whole_numbers(const std::string& text, std::vector<long long>& out) {
  std::istringstream in(text);
  std::string word;
  while (in >> word) {
    size_t used = 0;
    try {
      out.push_back(std::stoll(word, &used));
    } catch (const std::exception&) {
      return false;
    }
    if (used != word.size()) return false;
  }
  return true;
}

}  // namespace

void require_sane_metaimage_header(const std::filesystem::path& path) {
  const auto refuse = [&](const std::string& what) {
    throw InputError("cannot read " + path.string() + ": its MetaImage header " + what +
                     "; the file is damaged or is not a MetaImage: export the scan again");
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // the reader says it cannot open it
  std::string line;
  size_t bytes = 0;
  int ndims = 0;
  std::vector<long long> dim_size;
  bool dims_seen = false, sizes_seen = false;
  while (std::getline(in, line)) {
    bytes += line.size() + 1;
    if (bytes > kMaxHeaderBytes) refuse("runs past 64 KB without an ElementDataFile line");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trimmed(line).empty()) continue;
    if (line.size() > kMaxLineChars)
      refuse("has a line of " + std::to_string(line.size()) + " characters (at most " + std::to_string(kMaxLineChars) +
             " are allowed)");
    const size_t eq = line.find('=');
    if (eq == std::string::npos) refuse("has a line without \"=\" (every header line is Key = Value)");
    const std::string key = trimmed(line.substr(0, eq)), value = trimmed(line.substr(eq + 1));
    if (key == "NDims") {
      std::vector<long long> n;
      if (!whole_numbers(value, n) || n.size() != 1 || n[0] < 1 || n[0] > kMaxDims)
        refuse("has NDims = " + value.substr(0, 40) + "; it must be a whole number from 1 to " + std::to_string(kMaxDims));
      ndims = static_cast<int>(n[0]);
      dims_seen = true;
    } else if (key == "DimSize") {
      if (!whole_numbers(value, dim_size)) refuse("has DimSize = " + value.substr(0, 40) + ", not whole numbers");
      for (long long d : dim_size)
        if (d < 1) refuse("has DimSize = " + value.substr(0, 40) + "; every size must be at least 1");
      sizes_seen = true;
    } else if (key == "ElementDataFile") {
      if (!dims_seen) refuse("has no NDims line before ElementDataFile");
      if (!sizes_seen) refuse("has no DimSize line before ElementDataFile");
      if (static_cast<int>(dim_size.size()) != ndims)
        refuse("has " + std::to_string(dim_size.size()) + " DimSize values for NDims = " + std::to_string(ndims));
      return;  // the data follow (LOCAL) or are in the named file
    }
  }
  refuse("has no ElementDataFile line (add 'ElementDataFile = LOCAL' for data after the header)");
}

}  // namespace skelnav
