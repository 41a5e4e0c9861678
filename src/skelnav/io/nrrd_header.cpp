// NRRD header checks. Sections:
//   1. reading the header's fields (spec: teem's NRRD format, "NRRD000N" magic)
//   2. check_nrrd_header: space, units, space directions, spacing notes
//   3. nrrd_payload_source: where the voxel data lies and how it is encoded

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

// A NRRD "type" as stored (nullopt: unknown, or "block").
std::optional<StoredType> stored_type(std::string type) {
  std::transform(type.begin(), type.end(), type.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (type.size() > 2 && type.compare(type.size() - 2, 2, "_t") == 0) type.resize(type.size() - 2);
  using T = StoredType;
  static const std::map<std::string, StoredType> kTypes = {
      {"signed char", T::kInt8}, {"int8", T::kInt8}, {"uchar", T::kUint8}, {"unsigned char", T::kUint8},
      {"uint8", T::kUint8}, {"short", T::kInt16}, {"short int", T::kInt16}, {"signed short", T::kInt16},
      {"signed short int", T::kInt16}, {"int16", T::kInt16}, {"ushort", T::kUint16}, {"unsigned short", T::kUint16},
      {"unsigned short int", T::kUint16}, {"uint16", T::kUint16}, {"int", T::kInt32}, {"signed int", T::kInt32},
      {"int32", T::kInt32}, {"uint", T::kUint32}, {"unsigned int", T::kUint32}, {"uint32", T::kUint32},
      {"longlong", T::kInt64}, {"long long", T::kInt64}, {"long long int", T::kInt64}, {"signed long long", T::kInt64},
      {"signed long long int", T::kInt64}, {"int64", T::kInt64}, {"ulonglong", T::kUint64},
      {"unsigned long long", T::kUint64}, {"unsigned long long int", T::kUint64}, {"uint64", T::kUint64},
      {"float", T::kFloat32}, {"double", T::kFloat64}};
  const auto it = kTypes.find(type);
  if (it == kTypes.end()) return std::nullopt;
  return it->second;
}

[[noreturn]] void refuse_field(const fs::path& path, const std::string& name, const std::string& value,
                               const std::string& wrong, const std::string& fix) {
  throw InputError("cannot read " + path.string() + ": its NRRD field '" + name + ": " + value.substr(0, 80) + "' " +
                   wrong + "; " + fix);
}

int64_t count_field(const NrrdFields& h, const fs::path& path, const char* key, const char* name, int64_t lowest) {
  const std::string* text = field(h, key);
  if (text == nullptr) return 0;
  const std::optional<double> n = number(*text);
  if (!n || *n != std::floor(*n) || *n < static_cast<double>(lowest) || *n > 1e15)
    refuse_field(path, name, *text,
                 lowest < 0 ? "is not a byte count: it is 0 or more, or -1 for 'the data are the last bytes of the "
                              "file' (raw encoding only)"
                            : "is not a count of lines (0 or more)",
                 "fix the header");
  return static_cast<int64_t>(*n);
}

}  // namespace

PayloadSource nrrd_payload_source(const fs::path& path) {
  const NrrdFields h = read_fields(path);
  if (!h.is_nrrd)
    throw InputError("cannot read " + path.string() + ": it does not start with a NRRD magic line (\"NRRD0004\"); "
                     "check that it is a NRRD file and complete");
  PayloadSource s;
  s.what = path.string();
  const std::string* type = field(h, "type");
  if (type == nullptr)
    throw InputError("cannot read " + path.string() + ": its NRRD header has no 'type' field; add one (e.g. 'type: int16')");
  const std::optional<StoredType> stored = stored_type(*type);
  if (!stored)
    refuse_field(path, "type", *type, "is not a scalar type skelnav reads",
                 "store the voxels as an integer type of 8 to 64 bits, float or double");
  s.type = *stored;
  const std::string* sizes = field(h, "sizes");
  if (sizes == nullptr)
    throw InputError("cannot read " + path.string() + ": its NRRD header has no 'sizes' field; add one (e.g. 'sizes: 256 256 100')");
  s.values = 1;
  {
    std::stringstream in(*sizes);
    std::string word;
    int axes = 0;
    while (in >> word) {
      const std::optional<double> n = number(word);
      if (!n || *n < 1 || *n != std::floor(*n) || *n > 1e15)
        refuse_field(path, "sizes", *sizes, "holds '" + word + "', not a count of 1 or more", "fix the header");
      const auto count = static_cast<uint64_t>(*n);
      if (s.values > (uint64_t{1} << 60) / count / stored_type_bytes(s.type))
        refuse_field(path, "sizes", *sizes, "promises more voxels than any scan holds (beyond 2^60 bytes)",
                     "fix the header");
      s.values *= count;
      ++axes;
    }
    if (axes == 0) refuse_field(path, "sizes", *sizes, "gives no size", "fix the header");
  }
  const std::string encoding = field(h, "encoding") ? *field(h, "encoding") : std::string();
  if (encoding == "raw") s.encoding = PayloadEncoding::kRaw;
  else if (encoding == "gzip" || encoding == "gz") s.encoding = PayloadEncoding::kGzip;
  else if (encoding == "bzip2" || encoding == "bz2") s.encoding = PayloadEncoding::kBzip2;
  else if (encoding == "ascii" || encoding == "text" || encoding == "txt") s.encoding = PayloadEncoding::kAscii;
  else if (encoding == "hex") s.encoding = PayloadEncoding::kHex;
  else
    refuse_field(path, "encoding", encoding.empty() ? std::string("(missing)") : encoding,
                 "is not a NRRD encoding skelnav reads (raw, gzip, bzip2, ascii/text, hex)",
                 "save the file with one of them");
  if (const std::string* endian = field(h, "endian")) {
    if (*endian == "big") s.big_endian = true;
    else if (*endian != "little")
      refuse_field(path, "endian", *endian, "is neither 'little' nor 'big'", "fix the header");
  }
  s.line_skip = count_field(h, path, "lineskip", "line skip", 0);
  s.byte_skip = count_field(h, path, "byteskip", "byte skip", -1);
  if (s.byte_skip == -1 && s.encoding != PayloadEncoding::kRaw)
    refuse_field(path, "byte skip", "-1", "(the data are the file's last bytes) is allowed only with raw encoding, "
                 "not " + encoding, "give the number of bytes to skip instead");
  s.file = path;
  s.offset = h.header_bytes;
  if (const std::string* name = field(h, "datafile")) {
    if (name->rfind("LIST", 0) == 0 || name->find('%') != std::string::npos || name->find(' ') != std::string::npos)
      refuse_field(path, "data file", *name, "splits the voxels over several files, which skelnav does not read",
                   "join them into one data file (e.g. save the scan again from 3D Slicer)");
    const fs::path named(*name);
    s.file = named.is_absolute() || !path.has_parent_path() ? named : path.parent_path() / named;
    s.offset = 0;
    s.what = path.string() + " (data file " + s.file.filename().string() + ")";
    // Before anything opens it (a FIFO would block the reader forever, /dev/zero never end).
    std::error_code ec;
    const fs::file_status st = fs::status(s.file, ec);
    if (!ec && fs::exists(st) && !fs::is_regular_file(st))
      throw InputError("cannot read " + s.what + ": " + s.file.string() +
                       " is not a regular file (a pipe, device or folder); give the voxel data as a file");
  } else if (!h.ends_in_blank_line) {
    throw InputError("cannot read " + path.string() + ": its NRRD header names no data file and no voxel data "
                     "follows it (no blank line after the header); the file is cut or is a detached header "
                     "without its 'data file' field");
  }
  return s;
}

// ---------------------------------------------------------------- 4. 4-D files

namespace {

// A per-axis field's items: words, "quoted strings" and (vectors) kept whole.
std::vector<std::string> axis_items(const std::string& value) {
  std::vector<std::string> items;
  size_t at = 0;
  while (at < value.size()) {
    while (at < value.size() && (value[at] == ' ' || value[at] == '\t')) ++at;
    if (at >= value.size()) break;
    const char open = value[at];
    const char close = open == '(' ? ')' : open == '"' ? '"' : ' ';
    size_t end = value.find(close, at + 1);
    if (end == std::string::npos) end = value.size();
    else if (close != ' ') ++end;
    items.push_back(value.substr(at, end - at));
    at = end;
  }
  return items;
}

}  // namespace

NrrdShadow nrrd_3d_shadow(const fs::path& path) {
  NrrdShadow shadow;
  const NrrdFields h = read_fields(path);
  const std::string* dimension = field(h, "dimension");
  const std::string* directions = field(h, "spacedirections");
  if (!h.is_nrrd || dimension == nullptr || number(*dimension).value_or(0) <= 3 || directions == nullptr) return shadow;
  const auto dirs = space_directions(*directions);
  if (dirs.size() <= 3 || !dirs[0] || !dirs[1] || !dirs[2]) return shadow;
  for (size_t a = 3; a < dirs.size(); ++a)
    if (dirs[a]) return shadow;  // a 4th spatial axis: left to ITK
  for (const std::string& word : axis_items(*field(h, "sizes"))) shadow.sizes.push_back(std::atoll(word.c_str()));
  // The header's text with every per-axis field cut to its first three items.
  static const std::set<std::string> kPerAxis{"sizes", "spacings", "thicknesses", "axismins", "axismaxs", "centers",
                                              "centerings", "labels", "units", "kinds", "spacedirections"};
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::getline(in, line);
  shadow.text = line + "\n";
  uint64_t bytes = line.size() + 1;
  while (bytes < h.header_bytes && std::getline(in, line)) {
    bytes += line.size() + 1;
    const std::string text = trim(line);
    if (text.empty()) break;
    const size_t colon = text.find(": ");
    if (text[0] == '#' || colon == std::string::npos) {
      shadow.text += text + "\n";
      continue;
    }
    const std::string key = field_key(text.substr(0, colon));
    if (key == "datafile" || key == "encoding" || key == "byteskip" || key == "lineskip") continue;
    if (key == "dimension") {
      shadow.text += "dimension: 3\n";
    } else if (kPerAxis.count(key) > 0) {
      const std::vector<std::string> items = axis_items(text.substr(colon + 2));
      std::string kept;
      for (size_t i = 0; i < std::min<size_t>(3, items.size()); ++i) kept += (i ? " " : "") + items[i];
      shadow.text += text.substr(0, colon) + ": " + kept + "\n";
    } else {
      shadow.text += text + "\n";
    }
  }
  shadow.text += "encoding: raw\ndata file: /dev/null\n";
  return shadow;
}

}  // namespace skelnav
