// NRRD header checks. Sections:
//   1. reading the header's fields (spec: teem's NRRD format, "NRRD000N" magic)
//   2. check_nrrd_header: space, units, space directions, spacing notes
//   3. check_nrrd_payload: raw and gzip data sizes

#include "skelnav/io/nrrd_header.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <optional>
#include <sstream>
#include <system_error>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/gzip_stream.hpp"

namespace skelnav {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------- 1. fields

struct NrrdFields {
  bool is_nrrd = false;
  std::map<std::string, std::string> fields;  // name lower-case without spaces ("spacedirections") -> value
  uint64_t header_bytes = 0;                   // attached data starts here (after the blank line)
  bool ends_in_blank_line = false;             // false: a detached header (.nhdr) read to its end
};

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r')) --e;
  return s.substr(b, e - b);
}

std::string field_key(const std::string& name) {
  std::string key;
  for (const char c : name)
    if (c != ' ') key += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return key;
}

NrrdFields read_fields(const fs::path& path) {
  NrrdFields h;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("NRRD", 0) != 0) return h;
  h.is_nrrd = true;
  uint64_t bytes = line.size() + 1;
  constexpr uint64_t kMaxHeaderBytes = 1 << 20;  // a header is a few hundred bytes; data is not
  while (bytes < kMaxHeaderBytes && std::getline(in, line)) {
    bytes += line.size() + 1;
    const std::string text = trim(line);
    if (text.empty()) {
      h.ends_in_blank_line = true;
      break;
    }
    if (text[0] == '#') continue;
    const size_t colon = text.find(": ");
    const size_t key_value = text.find(":=");
    if (colon == std::string::npos || (key_value != std::string::npos && key_value < colon)) continue;
    const std::string key = field_key(text.substr(0, colon));
    h.fields[key] = trim(text.substr(colon + 2));
    if (key == "datafile" && h.fields[key].rfind("LIST", 0) == 0) break;  // file names follow, not fields
  }
  h.header_bytes = bytes;
  return h;
}

const std::string* field(const NrrdFields& h, const char* key) {
  const auto it = h.fields.find(key);
  return it == h.fields.end() ? nullptr : &it->second;
}

std::optional<double> number(const std::string& text) {
  const std::string t = trim(text);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size()) return std::nullopt;
  return v;
}

// The space directions, one per axis: nullopt for "none" (a non-spatial axis); an empty
// vector when the field cannot be parsed (ITK then says what is wrong).
std::vector<std::optional<std::array<double, 3>>> space_directions(const std::string& value) {
  std::vector<std::optional<std::array<double, 3>>> out;
  size_t at = 0;
  while (true) {
    while (at < value.size() && (value[at] == ' ' || value[at] == '\t')) ++at;
    if (at >= value.size()) return out;
    if (value.compare(at, 4, "none") == 0) {
      out.emplace_back(std::nullopt);
      at += 4;
      continue;
    }
    const size_t close = value.find(')', at);
    if (value[at] != '(' || close == std::string::npos) return {};
    std::stringstream parts(value.substr(at + 1, close - at - 1));
    std::array<double, 3> v{};
    std::string part;
    size_t n = 0;
    while (std::getline(parts, part, ',')) {
      const std::optional<double> x = number(part);
      if (!x || n == 3) return {};
      v[n++] = *x;
    }
    if (n != 3) return {};  // not a 3-D space: left to ITK
    out.emplace_back(v);
    at = close + 1;
  }
}

std::string vector_text(const std::array<double, 3>& v) {
  return "(" + number_text(v[0]) + "," + number_text(v[1]) + "," + number_text(v[2]) + ")";
}

// ---------------------------------------------------------------- 2. header

// The NRRD format's space names (its specification, "space:"), any case; teem refuses others.
bool is_nrrd_space(std::string name) {
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static const std::set<std::string> kSpaces{
      "right-anterior-superior", "ras", "left-anterior-superior", "las", "left-posterior-superior", "lps",
      "right-anterior-superior-time", "rast", "left-anterior-superior-time", "last", "left-posterior-superior-time",
      "lpst", "scanner-xyz", "scanner-xyz-time", "3d-right-handed", "3d-left-handed", "3d-right-handed-time",
      "3d-left-handed-time"};
  return kSpaces.count(name) > 0;
}

void refuse_misread_space(const NrrdFields& h, const fs::path& path) {
  if (const std::string* space = field(h, "space")) {
    if (!is_nrrd_space(*space))
      throw InputError(path.string() + " names NRRD space \"" + *space + "\", which is not a NRRD space; a 3-D scan's " +
                       "header says e.g. \"space: left-posterior-superior\" (or RAS, scanner-xyz): fix the header");
    if (*space == "left-anterior-superior" || *space == "LAS")
      throw InputError(path.string() + " is in NRRD space " + *space +
                       ", which this build's ITK (5.2) reads mirrored; convert it to left-posterior-superior "
                       "(LPS) or right-anterior-superior (RAS), e.g. by saving it from 3D Slicer");
  }
  if (const std::string* units = field(h, "spaceunits")) {
    std::string rest = *units;
    for (const char* mm : {"\"mm\"", " "})
      for (size_t at = rest.find(mm); at != std::string::npos; at = rest.find(mm)) rest.erase(at, std::strlen(mm));
    if (!rest.empty())
      throw InputError(path.string() + " gives its lengths in NRRD space units " + *units +
                       ", which this build's ITK reads as mm; convert the file to mm");
  }
}

// ITK replaces a singular direction matrix by the identity, and a zero vector makes a zero
// spacing: either way every mm coordinate would be made up.
void refuse_degenerate_directions(const NrrdFields& h, const fs::path& path) {
  const std::string* value = field(h, "spacedirections");
  if (value == nullptr) return;
  const auto dirs = space_directions(*value);
  std::vector<std::pair<size_t, std::array<double, 3>>> spatial;  // (axis, vector)
  for (size_t a = 0; a < dirs.size(); ++a)
    if (dirs[a]) spatial.emplace_back(a, *dirs[a]);
  const std::string what = path.string() + " has degenerate NRRD space directions (" + *value + "): ";
  const std::string fix =
      "; its mm coordinates cannot be known (ITK 5.2 reads it with an identity matrix or a zero spacing in their "
      "place): fix the header (one nonzero vector per axis, no two parallel) or export the scan again";
  std::vector<std::array<double, 3>> unit;
  for (const auto& [axis, v] : spatial) {
    const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(norm > 0) || !std::isfinite(norm))
      throw InputError(what + "axis " + std::to_string(axis) + " has the vector " + vector_text(v) +
                       (std::isfinite(norm) ? ", of length 0" : ", which is not finite") + fix);
    unit.push_back({v[0] / norm, v[1] / norm, v[2] / norm});
  }
  if (unit.size() != 3) return;  // a 2-D or 4-D file: refused or described elsewhere
  constexpr double kParallel = 1e-6;  // 1 - |cos| below this: the same line (within 0.08 deg)
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = i + 1; j < 3; ++j) {
      const double cos = unit[i][0] * unit[j][0] + unit[i][1] * unit[j][1] + unit[i][2] * unit[j][2];
      if (1 - std::abs(cos) < kParallel)
        throw InputError(what + "axes " + std::to_string(spatial[i].first) + " and " +
                         std::to_string(spatial[j].first) + " point along the same line (" +
                         vector_text(spatial[i].second) + " and " + vector_text(spatial[j].second) + ")" + fix);
    }
  const auto& u = unit;
  const double det = u[0][0] * (u[1][1] * u[2][2] - u[1][2] * u[2][1]) -
                     u[0][1] * (u[1][0] * u[2][2] - u[1][2] * u[2][0]) +
                     u[0][2] * (u[1][0] * u[2][1] - u[1][1] * u[2][0]);
  if (std::abs(det) < kParallel) throw InputError(what + "the three vectors lie in one plane" + fix);
}

}  // namespace

std::vector<std::string> check_nrrd_header(const fs::path& path) {
  const NrrdFields h = read_fields(path);
  if (!h.is_nrrd) return {};
  refuse_misread_space(h, path);
  refuse_degenerate_directions(h, path);
  std::vector<std::string> notes;
  if (field(h, "spacedirections") == nullptr && field(h, "spacings") == nullptr)
    notes.push_back("note: no spacing in the header; 1 mm assumed (" + path.filename().string() +
                    " has neither space directions nor spacings, so its lengths in mm are voxel counts)");
  return notes;
}

// ---------------------------------------------------------------- 3. payload

namespace {

// Bytes per value of a NRRD "type" (0: unknown, or "block").
uint64_t type_bytes(std::string type) {
  std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (type.size() > 2 && type.compare(type.size() - 2, 2, "_t") == 0) type.resize(type.size() - 2);
  static const std::map<std::string, uint64_t> kBytes = {
      {"signed char", 1}, {"int8", 1}, {"uchar", 1}, {"unsigned char", 1}, {"uint8", 1},
      {"short", 2}, {"short int", 2}, {"signed short", 2}, {"signed short int", 2}, {"int16", 2},
      {"ushort", 2}, {"unsigned short", 2}, {"unsigned short int", 2}, {"uint16", 2},
      {"int", 4}, {"signed int", 4}, {"int32", 4}, {"uint", 4}, {"unsigned int", 4}, {"uint32", 4},
      {"longlong", 8}, {"long long", 8}, {"long long int", 8}, {"signed long long", 8},
      {"signed long long int", 8}, {"int64", 8}, {"ulonglong", 8}, {"unsigned long long", 8},
      {"unsigned long long int", 8}, {"uint64", 8}, {"float", 4}, {"double", 8}};
  const auto it = kBytes.find(type);
  return it == kBytes.end() ? 0 : it->second;
}

// sizes x type bytes; nullopt when unknown or beyond 2^62 (ITK refuses such a header itself).
std::optional<uint64_t> promised_bytes(const NrrdFields& h) {
  const std::string* type = field(h, "type");
  const std::string* sizes = field(h, "sizes");
  if (type == nullptr || sizes == nullptr) return std::nullopt;
  uint64_t bytes = type_bytes(*type);
  if (bytes == 0) return std::nullopt;
  std::stringstream in(*sizes);
  std::string word;
  while (in >> word) {
    const std::optional<double> n = number(word);
    if (!n || *n < 1 || *n != std::floor(*n) || *n > 1e15) return std::nullopt;
    const auto count = static_cast<uint64_t>(*n);
    if (bytes > (uint64_t{1} << 62) / count) return std::nullopt;
    bytes *= count;
  }
  return bytes;
}

[[noreturn]] void throw_short(const fs::path& path, uint64_t holds, uint64_t promised, const std::string& where) {
  throw InputError("cannot read " + path.string() + ": the file holds " + std::to_string(holds) +
                   " bytes of voxel data" + where + ", the header promises " + std::to_string(promised) +
                   " (truncated file?); copy or export it again");
}

}  // namespace

void check_nrrd_payload(const fs::path& path) {
  const NrrdFields h = read_fields(path);
  if (!h.is_nrrd) return;
  const std::optional<uint64_t> promised = promised_bytes(h);
  if (!promised) return;
  const std::string* encoding = field(h, "encoding");
  const bool raw = encoding != nullptr && *encoding == "raw";
  const bool gzip = encoding != nullptr && (*encoding == "gzip" || *encoding == "gz");
  if (!raw && !gzip) return;
  if (const std::string* lines = field(h, "lineskip"); lines != nullptr && number(*lines).value_or(1) != 0) return;
  double byte_skip = 0;
  if (const std::string* skip = field(h, "byteskip")) {
    const std::optional<double> n = number(*skip);
    if (!n || *n < -1) return;
    byte_skip = *n;
  }
  // Where the data is: after the header, or in the detached data file.
  fs::path data = path;
  uint64_t offset = h.header_bytes;
  std::string where;
  if (const std::string* name = field(h, "datafile")) {
    if (name->rfind("LIST", 0) == 0 || name->find('%') != std::string::npos) return;  // several files
    const fs::path named(*name);
    data = named.is_absolute() || !path.has_parent_path() ? named : path.parent_path() / named;
    offset = 0;
    where = " in " + data.filename().string();
  } else if (!h.ends_in_blank_line) {
    return;  // no data after the header at all: ITK says so
  }
  std::error_code ec;
  const uintmax_t file_bytes = fs::file_size(data, ec);
  if (ec) return;  // a missing data file: ITK names it
  if (raw) {
    // byte skip -1: the data are the file's last bytes.
    if (byte_skip >= 0) offset += static_cast<uint64_t>(byte_skip);
    const uint64_t holds = file_bytes > offset ? file_bytes - offset : 0;
    if (holds < *promised) throw_short(path, holds, *promised, where);
    return;
  }
  if (byte_skip < 0) return;  // not allowed with gzip: ITK says so
  // For gzip, byte skip counts decompressed bytes.
  const uint64_t needed = *promised + static_cast<uint64_t>(byte_skip);
  const GzipStreamBytes stream = gzip_stream_bytes(data, offset, needed);
  if (stream.corrupt)
    throw InputError("cannot read " + path.string() + ": its gzip-encoded voxel data" + where +
                     " is corrupt (" + stream.error + "); the file is damaged: copy or export it again");
  if (stream.bytes < needed) {  // (a stream cut after the voxels reads whole)
    const uint64_t holds = stream.bytes > static_cast<uint64_t>(byte_skip) ? stream.bytes - static_cast<uint64_t>(byte_skip) : 0;
    throw_short(path, holds, *promised, where + " (after decompression)");
  }
}

}  // namespace skelnav
