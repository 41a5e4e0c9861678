// The series of a set of DICOM files from their headers (see the header for the rules).

#include "skelnav/io/dicom_series_listing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include "skelnav/core/parallel.hpp"

// GDCM (private to io/)
#include <gdcmImageHelper.h>
#include <gdcmReader.h>
#include <gdcmStringFilter.h>

namespace skelnav::detail {
namespace {

const gdcm::Tag kModality(0x0008, 0x0060);
const gdcm::Tag kSeriesDescription(0x0008, 0x103e);
const gdcm::Tag kSequenceName(0x0018, 0x0024);
const gdcm::Tag kSliceThickness(0x0018, 0x0050);
const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kSeriesNumber(0x0020, 0x0011);
const gdcm::Tag kInstanceNumber(0x0020, 0x0013);
const gdcm::Tag kPosition(0x0020, 0x0032);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kColumns(0x0028, 0x0011);
const gdcm::Tag kPixelDataGroup(0x7fe0, 0x0000);  // (the header is read up to it)

// What the listing needs of one file's header: GDCM's text of each element (empty when absent;
// the ImagePositionPatient text for the slice spacing check), and its position and orientation as GDCM's image helper finds them (ImagePositionPatient and
// ImageOrientationPatient, or an enhanced image's functional groups).
struct FileHeader {
  bool is_slice = false;
  std::string modality, description, sequence_name, slice_thickness, series_uid, series_number, instance_number,
      rows, columns, position;
  std::vector<double> origin_mm, cosines;
};

std::string text_of(const gdcm::StringFilter& filter, const gdcm::DataSet& ds, const gdcm::Tag& tag) {
  return ds.FindDataElement(tag) ? filter.ToString(tag) : std::string();
}

FileHeader read_header(const std::string& file) {
  FileHeader h;
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  try {
    if (!reader.ReadUpToTag(kPixelDataGroup, {})) return h;  // not DICOM, or its header does not parse
  } catch (const std::exception&) {
    return h;
  }
  const gdcm::File& f = reader.GetFile();
  const gdcm::DataSet& ds = f.GetDataSet();
  if (!ds.FindDataElement(kRows) || !ds.FindDataElement(kColumns)) return h;  // no image
  gdcm::StringFilter filter;
  filter.SetFile(f);
  h.modality = text_of(filter, ds, kModality);
  h.description = text_of(filter, ds, kSeriesDescription);
  h.sequence_name = text_of(filter, ds, kSequenceName);
  h.slice_thickness = text_of(filter, ds, kSliceThickness);
  h.series_uid = text_of(filter, ds, kSeriesUid);
  h.series_number = text_of(filter, ds, kSeriesNumber);
  h.instance_number = text_of(filter, ds, kInstanceNumber);
  h.rows = text_of(filter, ds, kRows);
  h.columns = text_of(filter, ds, kColumns);
  h.position = text_of(filter, ds, kPosition);
  h.origin_mm = gdcm::ImageHelper::GetOriginValue(f);
  h.cosines = gdcm::ImageHelper::GetDirectionCosinesValue(f);
  h.is_slice = h.origin_mm.size() >= 3 && h.cosines.size() >= 6;
  return h;
}

// GDCM's series identifier: the UID, refined by the series details, only [.a-zA-Z0-9] kept.
std::string series_identifier(const FileHeader& h) {
  const std::string& uid = h.series_uid;
  std::string id = uid;
  for (const std::string* detail : {&h.series_number, &h.sequence_name, &h.slice_thickness, &h.rows, &h.columns}) {
    const std::string& value = *detail;
    if (id == uid && !value.empty()) id += '.';
    id += value;
  }
  id.erase(std::remove_if(id.begin(), id.end(),
                          [](char c) {
                            return !(c == '.' || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                                     (c >= '0' && c <= '9'));
                          }),
           id.end());
  return id;
}

// The files' ImagePositionPatient values, read as three numbers; empty when one is not.
std::vector<Vec3> positions_of(const std::vector<size_t>& files, const std::vector<FileHeader>& headers) {
  std::vector<Vec3> positions(files.size());
  for (size_t f = 0; f < files.size(); ++f) {
    Vec3& p = positions[f];
    if (std::sscanf(headers[files[f]].position.c_str(), "%lf\\%lf\\%lf", &p[0], &p[1], &p[2]) != 3) return {};
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return {};
  }
  return positions;
}

// Sorted along the first file's slice normal; false when two positions are equal (or all are).
bool sort_by_position(std::vector<size_t>& files, const std::vector<FileHeader>& headers) {
  const std::vector<double>& cosines = headers[files.front()].cosines;
  const std::array<double, 3> normal{cosines[1] * cosines[5] - cosines[2] * cosines[4],
                                     cosines[2] * cosines[3] - cosines[0] * cosines[5],
                                     cosines[0] * cosines[4] - cosines[1] * cosines[3]};
  std::vector<std::pair<double, size_t>> along;
  for (size_t f : files) {
    const std::vector<double>& p = headers[f].origin_mm;
    along.emplace_back(normal[0] * p[0] + normal[1] * p[1] + normal[2] * p[2], f);
  }
  std::stable_sort(along.begin(), along.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (along.front().first == along.back().first) return false;
  for (size_t i = 0; i + 1 < along.size(); ++i)
    if (along[i].first == along[i + 1].first) return false;
  for (size_t i = 0; i < along.size(); ++i) files[i] = along[i].second;
  return true;
}

// Sorted by InstanceNumber (-1 when absent); false when two files share one.
bool sort_by_instance(std::vector<size_t>& files, const std::vector<FileHeader>& headers) {
  std::vector<std::pair<long, size_t>> numbered;
  std::set<long> seen;
  for (size_t f : files) {
    const std::string& text = headers[f].instance_number;
    const long n = text.empty() ? -1 : std::strtol(text.c_str(), nullptr, 10);
    if (!seen.insert(n).second) return false;
    numbered.emplace_back(n, f);
  }
  std::sort(numbered.begin(), numbered.end());
  for (size_t i = 0; i < numbered.size(); ++i) files[i] = numbered[i].second;
  return true;
}

}  // namespace

std::string trimmed_text(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

std::vector<ListedDicomSeries> list_dicom_series(const std::vector<std::string>& files, int threads) {
  std::vector<FileHeader> headers(files.size());
  RunContext ctx;
  ctx.threads = std::max(threads, 1);
  parallel_for(ctx, 0, static_cast<int64_t>(files.size()),
               [&](int64_t f) { headers[static_cast<size_t>(f)] = read_header(files[static_cast<size_t>(f)]); });

  std::map<std::string, std::vector<size_t>> by_id;  // (GDCM's order of series: by identifier)
  for (size_t f = 0; f < files.size(); ++f)
    if (headers[f].is_slice) by_id[series_identifier(headers[f])].push_back(f);
  std::vector<ListedDicomSeries> listed;
  for (auto& [id, members] : by_id) {
    std::sort(members.begin(), members.end(), [&](size_t a, size_t b) { return files[a] < files[b]; });
    if (!sort_by_position(members, headers)) sort_by_instance(members, headers);
    ListedDicomSeries s;
    s.gdcm_id = id;
    const FileHeader& first = headers[members.front()];
    s.uid = trimmed_text(first.series_uid);
    s.description = trimmed_text(first.description);
    s.modality = trimmed_text(first.modality);
    for (size_t f : members) s.files.push_back(files[f]);
    s.positions_mm = positions_of(members, headers);
    listed.push_back(std::move(s));
  }
  return listed;
}

}  // namespace skelnav::detail
