// Image reading and writing through ITK 5.2. Sections:
//   1. format detection and ITK <-> Geometry conversion
//   2. DICOM folders: series listing and selection (GDCM)
//   3. header-only reading (read_image_info)
//   4. reading voxels (read_scan)
//   5. writing (write_volume), atomic, including detached-header formats
//
// The ImageIO of each format is created explicitly (no reliance on ITK's factory
// registration), so only the formats we document are ever read or written.

#include "skelnav/io/image_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/dicom_cine.hpp"
#include "skelnav/io/dicom_payload.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/nifti_payload.hpp"
#include "skelnav/io/nrrd_header.hpp"

// ITK (private to this file)
#include <itkGDCMImageIO.h>
#include <itkGDCMSeriesFileNames.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesReader.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

namespace skelnav {
namespace {

namespace fs = std::filesystem;
using FloatImage = itk::Image<float, 3>;

// ---------------------------------------------------------------- 1. formats

enum class Format { kNifti, kNrrd, kMeta, kDicom, kUnknown };

const char* format_name(Format f) {
  switch (f) {
    case Format::kNifti: return "NIfTI";
    case Format::kNrrd: return "NRRD";
    case Format::kMeta: return "MetaImage";
    case Format::kDicom: return "DICOM series";
    default: return "unknown";
  }
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

Format format_of_extension(const fs::path& path) {
  const std::string ext = lower(full_extension(path));
  if (ext == ".nii" || ext == ".nii.gz") return Format::kNifti;
  if (ext == ".nrrd" || ext == ".nhdr") return Format::kNrrd;
  if (ext == ".mha" || ext == ".mhd") return Format::kMeta;
  if (ext == ".dcm" || ext == ".ima") return Format::kDicom;
  return Format::kUnknown;
}

itk::ImageIOBase::Pointer make_io(Format f) {
  switch (f) {
    case Format::kNifti: return itk::NiftiImageIO::New().GetPointer();
    case Format::kNrrd: return itk::NrrdImageIO::New().GetPointer();
    case Format::kMeta: return itk::MetaImageIO::New().GetPointer();
    case Format::kDicom: return itk::GDCMImageIO::New().GetPointer();
    default: return nullptr;
  }
}

const char* kReadableFormats =
    "a DICOM folder, NIfTI (.nii, .nii.gz), NRRD (.nrrd, .nhdr) or MetaImage (.mha, .mhd)";

std::string itk_message(const itk::ExceptionObject& e) {
  std::string d = e.GetDescription();
  while (!d.empty() && (d.back() == '\n' || d.back() == ' ')) d.pop_back();
  return d;
}

// A file's format: by extension, else by asking each reader whether it can read it.
Format detect_file_format(const fs::path& path) {
  const Format by_name = format_of_extension(path);
  if (by_name != Format::kUnknown) return by_name;
  for (Format f : {Format::kNifti, Format::kNrrd, Format::kMeta, Format::kDicom}) {
    if (make_io(f)->CanReadFile(path.c_str())) return f;
  }
  throw InputError("cannot read " + path.string() + ": unsupported or unrecognised format; skelnav reads " +
                   kReadableFormats);
}

std::string component_name(itk::IOComponentEnum c) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR: return "uint8";
    case C::CHAR: return "int8";
    case C::USHORT: return "uint16";
    case C::SHORT: return "int16";
    case C::UINT: return "uint32";
    case C::INT: return "int32";
    case C::ULONG: return "uint64";
    case C::LONG: return "int64";
    case C::ULONGLONG: return "uint64";
    case C::LONGLONG: return "int64";
    case C::FLOAT: return "float32";
    case C::DOUBLE: return "float64";
    default: return itk::ImageIOBase::GetComponentTypeAsString(c);
  }
}

Geometry geometry_of(const FloatImage* image) {
  Geometry g;
  const auto size = image->GetLargestPossibleRegion().GetSize();
  const auto& spacing = image->GetSpacing();
  const auto& origin = image->GetOrigin();
  const auto& dir = image->GetDirection();
  for (int a = 0; a < 3; ++a) {
    g.dims[a] = static_cast<int64_t>(size[a]);
    g.spacing_mm[a] = spacing[a];
    g.origin_mm[a] = origin[a];
    for (int c = 0; c < 3; ++c) g.direction[static_cast<size_t>(3 * a + c)] = dir(a, c);
  }
  return g;
}

// Geometry from an ImageIO's header (first three axes; missing axes are unit).
Geometry geometry_of(const itk::ImageIOBase& io) {
  Geometry g;
  const unsigned n = io.GetNumberOfDimensions();
  for (unsigned a = 0; a < 3; ++a) {
    if (a < n) {
      g.dims[a] = static_cast<int64_t>(io.GetDimensions(a));
      g.spacing_mm[a] = io.GetSpacing(a);
      g.origin_mm[a] = io.GetOrigin(a);
    } else {
      g.dims[a] = 1;
    }
  }
  for (unsigned c = 0; c < 3; ++c) {
    if (c >= n) continue;
    const std::vector<double> col = io.GetDirection(c);
    for (unsigned r = 0; r < 3; ++r) g.direction[3 * r + c] = r < col.size() ? col[r] : (r == c ? 1.0 : 0.0);
  }
  // A degenerate direction (some writers leave it zero) means "unknown": identity, as ITK's reader does.
  const auto& d = g.direction;
  const double det = d[0] * (d[4] * d[8] - d[5] * d[7]) - d[1] * (d[3] * d[8] - d[5] * d[6]) +
                     d[2] * (d[3] * d[7] - d[4] * d[6]);
  if (!(std::abs(det) > 1e-6)) g.direction = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (double& v : g.direction)
    if (v == 0) v = 0;  // no -0 (NIfTI's RAS -> LPS flip makes them) in reports
  return g;
}

// ---------------------------------------------------------------- 2. DICOM folders

struct DicomFolder {
  fs::path folder;
  std::vector<DicomSeriesInfo> series;           // most slices first
  std::vector<std::vector<std::string>> files;   // parallel to series, sorted along the normal
};

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

DicomFolder scan_dicom_folder(const fs::path& folder) {
  DicomFolder result;
  result.folder = folder;
  auto names = itk::GDCMSeriesFileNames::New();
  names->SetUseSeriesDetails(true);
  names->SetDirectory(folder.string());
  std::vector<std::string> ids;
  try {
    ids = names->GetSeriesUIDs();
  } catch (const itk::ExceptionObject& e) {
    throw InputError("cannot list DICOM series in " + folder.string() + ": " + itk_message(e));
  }
  for (const std::string& id : ids) {
    std::vector<std::string> files = names->GetFileNames(id);
    if (files.empty()) continue;
    DicomSeriesInfo info;
    info.gdcm_id = id;
    info.uid = id;
    info.slices = static_cast<int64_t>(files.size());
    auto io = itk::GDCMImageIO::New();
    io->LoadPrivateTagsOff();
    io->SetFileName(files.front());
    try {
      io->ReadImageInformation();
      std::string value;
      if (io->GetValueFromTag("0020|000e", value)) info.uid = trimmed(value);
      if (io->GetValueFromTag("0008|103e", value)) info.description = trimmed(value);
      if (io->GetValueFromTag("0008|0060", value)) info.modality = trimmed(value);
    } catch (const itk::ExceptionObject&) {
      // keep GDCM's identifier; the full read reports a real problem
    }
    result.series.push_back(std::move(info));
    result.files.push_back(std::move(files));
  }
  // Most slices first; ties keep GDCM's order (stable).
  std::vector<size_t> order(result.series.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return result.series[a].slices > result.series[b].slices; });
  DicomFolder sorted;
  sorted.folder = folder;
  for (size_t i : order) {
    sorted.series.push_back(result.series[i]);
    sorted.files.push_back(std::move(result.files[i]));
  }
  return sorted;
}

// Index of the series to read in a scanned folder.
size_t select_series(const DicomFolder& d, const std::string& wanted) {
  if (d.series.empty()) {
    throw InputError("no DICOM series found in folder " + d.folder.string() +
                     "; pass a folder that holds the .dcm files of one scan (or a NIfTI/NRRD/MetaImage file)");
  }
  if (wanted.empty()) return 0;
  for (size_t i = 0; i < d.series.size(); ++i)
    if (d.series[i].gdcm_id == wanted) return i;
  for (size_t i = 0; i < d.series.size(); ++i)
    if (d.series[i].uid == wanted) return i;  // most slices first, so the largest sub-series of that UID
  std::string known;
  for (const auto& s : d.series) known += "\n  " + s.uid + " (" + std::to_string(s.slices) + " slices)";
  throw InputError("DICOM series " + wanted + " is not in " + d.folder.string() +
                   "; run `skelnav info " + d.folder.string() + "` to list its series:" + known);
}

// A DICOM path (folder or one file) resolved to a folder and the wanted series.
struct DicomRequest {
  fs::path folder;
  std::string series_uid;
};

DicomRequest dicom_request(const fs::path& path, const ReadOptions& options) {
  if (fs::is_directory(path)) return {path, options.series_uid};
  // One DICOM file: the series holding it, in its folder.
  auto io = itk::GDCMImageIO::New();
  io->SetFileName(path.string());
  std::string uid;
  try {
    io->ReadImageInformation();
    std::string value;
    if (io->GetValueFromTag("0020|000e", value)) uid = trimmed(value);
  } catch (const itk::ExceptionObject& e) {
    throw InputError("cannot read DICOM file " + path.string() + ": " + itk_message(e) +
                     "; pass the folder that holds the series");
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return {folder, options.series_uid.empty() ? uid : options.series_uid};
}

void require_exists(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError("input " + path.string() + " does not exist; check the path (skelnav reads " +
                     kReadableFormats + ")");
  }
}

// ---------------------------------------------------------------- 3. header only

using SeriesReader = itk::ImageSeriesReader<FloatImage>;

SeriesReader::Pointer make_series_reader(const std::vector<std::string>& files, const fs::path& folder) {
  auto io = itk::GDCMImageIO::New();
  io->LoadPrivateTagsOff();
  auto reader = SeriesReader::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  (void)folder;
  return reader;
}

}  // namespace

ImageInfo read_image_info(const fs::path& path, const ReadOptions& options) {
  require_exists(path);
  ImageInfo info;
  info.path = path;
  const bool folder = fs::is_directory(path);
  const Format format = folder ? Format::kDicom : detect_file_format(path);
  info.format = format_name(format);
  if (format == Format::kDicom) {
    const DicomRequest req = dicom_request(path, options);
    const DicomFolder d = scan_dicom_folder(req.folder);
    const size_t chosen = select_series(d, req.series_uid);
    info.series = d.series;
    info.selected_uid = d.series[chosen].gdcm_id;
    auto reader = make_series_reader(d.files[chosen], req.folder);
    try {
      reader->UpdateOutputInformation();
    } catch (const itk::ExceptionObject& e) {
      throw InputError("cannot read DICOM series " + d.series[chosen].uid + " in " + req.folder.string() + ": " +
                       itk_message(e));
    }
    const itk::ImageIOBase* io = reader->GetImageIO();
    info.geometry = geometry_of(reader->GetOutput());
    info.dimension = d.files[chosen].size() > 1 ? 3 : static_cast<int>(io->GetNumberOfDimensions());
    if (d.files[chosen].size() == 1) info.dimension = info.geometry.dims[2] > 1 ? 3 : 2;
    info.component_type = component_name(io->GetComponentType());
    info.components = static_cast<int>(io->GetNumberOfComponents());
    if (const std::string cine = dicom_cine_frames(d.files[chosen].front()); !cine.empty())
      info.notes.push_back("note: a cine (time) series, not a volume: " + cine + "; its spacing along k is a time");
    return info;
  }
  if (format == Format::kNrrd) info.notes = check_nrrd_header(path);
  auto io = make_io(format);
  io->SetFileName(path.string());
  try {
    if (!io->CanReadFile(path.c_str())) {
      throw InputError("cannot read " + path.string() + ": it is not a valid " + format_name(format) +
                       " file; check that it is complete and has the right extension");
    }
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    // ITK's "orthonormal direction cosines" says neither what is wrong nor what to do.
    if (format == Format::kNifti)
      if (const std::string problem = nifti_sform_problem(path); !problem.empty()) throw InputError(problem);
    throw InputError("cannot read " + path.string() + " as " + format_name(format) + ": " + itk_message(e));
  }
  info.dimension = static_cast<int>(io->GetNumberOfDimensions());
  info.geometry = geometry_of(*io);
  if (format == Format::kNifti) {
    const NiftiHeaderFixes fixes = nifti_header_fixes(path);
    info.geometry.origin_mm = info.geometry.origin_mm * fixes.origin_to_mm;
    // ITK reads a spacing of 0 or NaN as 1 mm: every length would be made up.
    for (int a = 0; a < 3; ++a)
      if (fixes.pixdim_missing[a] && info.geometry.spacing_mm[a] == 1.0 && info.geometry.dims[a] > 1)
        throw InputError(path.string() + " gives no voxel spacing along axis " + std::to_string(a) +
                         " (pixdim[" + std::to_string(a + 1) + "] is 0 or NaN); fix its header");
  }
  info.component_type = component_name(io->GetComponentType());
  info.components = static_cast<int>(io->GetNumberOfComponents());
  return info;
}

// ---------------------------------------------------------------- 4. voxels

namespace {

void require_scalar_3d(const ImageInfo& info) {
  const std::string what = info.path.string();
  if (info.components != 1) {
    throw InputError(what + " is a vector image (" + std::to_string(info.components) +
                     " components per voxel); skelnav needs a scalar scan: extract one component first");
  }
  if (info.dimension < 3) {
    throw InputError(what + " is a 2-D image; skelnav needs a 3-D volume (a DICOM series or a 3-D file)");
  }
  if (info.dimension > 3) {
    throw InputError(what + " has " + std::to_string(info.dimension) +
                     " dimensions; skelnav needs a 3-D volume: extract one 3-D frame first");
  }
  for (int a = 0; a < 3; ++a) {
    if (info.geometry.dims[a] < 2) {
      throw InputError(what + " has a single voxel along axis " + std::to_string(a) +
                       " (a 2-D image); skelnav needs a 3-D volume with at least 2 voxels per axis");
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (!(info.geometry.spacing_mm[a] > 0) || !std::isfinite(info.geometry.spacing_mm[a])) {
      throw InputError(what + " has an invalid voxel spacing along axis " + std::to_string(a) +
                       "; fix its header");
    }
  }
}

// MetaIO reports a truncated raw payload on stderr but does not fail: compare the
// data file's size with what the header promises (uncompressed data only).
void check_meta_payload(const fs::path& path) {
  auto io = itk::MetaImageIO::New();
  io->SetFileName(path.string());
  io->ReadImageInformation();
  const MetaImage* meta = io->GetMetaImagePointer();
  if (meta == nullptr || meta->CompressedData()) return;
  const std::string data = meta->ElementDataFileName();
  const bool local = data == "LOCAL" || data == "Local" || data == "local";
  const fs::path data_path = local ? path : (path.has_parent_path() ? path.parent_path() / data : fs::path(data));
  std::error_code ec;
  const auto bytes = fs::file_size(data_path, ec);
  if (ec) return;  // a file list or pattern: ITK checks those itself
  const uintmax_t expected = static_cast<uintmax_t>(io->GetImageSizeInBytes());
  if (bytes < expected) {
    throw InputError("cannot read " + path.string() + ": its voxel data is truncated (" + std::to_string(bytes) +
                     " bytes in " + data_path.filename().string() + ", the header promises " +
                     std::to_string(expected) + "); the file is incomplete: copy or export it again");
  }
}

template <class S, class T>
void convert_from(const void* src, T* dst, size_t n, const fs::path& what) {
  const S* s = static_cast<const S*>(src);
  if constexpr (std::is_same_v<T, int64_t> && std::is_same_v<S, unsigned long long>) {
    for (size_t i = 0; i < n; ++i)
      if (s[i] > static_cast<unsigned long long>(std::numeric_limits<int64_t>::max()))
        throw InputError("cannot read " + what.string() + " as labels: it holds the value " + std::to_string(s[i]) +
                         ", beyond 2^63 - 1; renumber its labels");
  }
  for (size_t i = 0; i < n; ++i) dst[i] = static_cast<T>(s[i]);
}

// Converts n scalars of the IO's component type to T (float, or int64 for integer labels).
template <class T>
void convert_to(itk::IOComponentEnum c, const void* src, T* dst, size_t n, const fs::path& what) {
  using C = itk::IOComponentEnum;
  switch (c) {
    case C::UCHAR: return convert_from<unsigned char>(src, dst, n, what);
    case C::CHAR: return convert_from<signed char>(src, dst, n, what);
    case C::USHORT: return convert_from<unsigned short>(src, dst, n, what);
    case C::SHORT: return convert_from<short>(src, dst, n, what);
    case C::UINT: return convert_from<unsigned int>(src, dst, n, what);
    case C::INT: return convert_from<int>(src, dst, n, what);
    case C::ULONG: return convert_from<unsigned long long>(src, dst, n, what);  // 64 bits on Linux
    case C::LONG: return convert_from<long>(src, dst, n, what);
    case C::ULONGLONG: return convert_from<unsigned long long>(src, dst, n, what);
    case C::LONGLONG: return convert_from<long long>(src, dst, n, what);
    case C::FLOAT:
    case C::DOUBLE:
      if constexpr (std::is_same_v<T, float>) {
        if (c == C::FLOAT) return convert_from<float>(src, dst, n, what);
        return convert_from<double>(src, dst, n, what);
      }
      [[fallthrough]];
    default:
      throw InputError("cannot read " + what.string() + ": unsupported voxel type " +
                       itk::ImageIOBase::GetComponentTypeAsString(c) +
                       (std::is_same_v<T, float> ? "; convert it to an integer or float type"
                                                 : " for labels; store them as integers"));
  }
}

// Reads the whole image an IO (whose information is read) describes into `dst`
// (n values), converting from the stored type: no second copy of the scan as T.
template <class T>
void read_into(itk::ImageIOBase& io, T* dst, size_t n, const fs::path& what) {
  const unsigned nd = io.GetNumberOfDimensions();
  itk::ImageIORegion region(nd);
  size_t count = 1;
  for (unsigned d = 0; d < nd; ++d) {
    region.SetIndex(d, 0);
    region.SetSize(d, io.GetDimensions(d));
    count *= io.GetDimensions(d);
  }
  if (count != n || io.GetNumberOfComponents() != 1) {
    throw InputError("cannot read " + what.string() + ": it holds " + std::to_string(count) + " voxels of " +
                     std::to_string(io.GetNumberOfComponents()) + " components where " + std::to_string(n) +
                     " scalars were expected; check that every file of the series has the same size");
  }
  io.SetIORegion(region);
  if (std::is_same_v<T, float> && io.GetComponentType() == itk::IOComponentEnum::FLOAT) {
    io.Read(dst);
    return;
  }
  std::vector<char> raw(static_cast<size_t>(io.GetImageSizeInBytes()));
  io.Read(raw.data());
  convert_to(io.GetComponentType(), raw.data(), dst, n, what);
}

// The volume stacks the files in order at one spacing, so their positions along the slice
// normal must step evenly. A file present twice (GDCM then cannot sort and keeps the names'
// order) or missing slices would otherwise give a volume whose mm coordinates are invented.
void check_slice_positions(const std::vector<std::string>& files, const std::vector<Vec3>& positions_mm,
                           const Geometry& g) {
  const Vec3 normal{g.direction[2], g.direction[5], g.direction[8]};  // the k axis (column 2)
  std::vector<double> along(files.size());
  for (size_t f = 0; f < files.size(); ++f) along[f] = dot(positions_mm[f], normal);
  std::vector<size_t> order(files.size());
  for (size_t f = 0; f < order.size(); ++f) order[f] = f;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return along[a] < along[b]; });
  for (size_t i = 0; i + 1 < order.size(); ++i)
    if (std::abs(along[order[i + 1]] - along[order[i]]) < 1e-3)
      throw InputError("DICOM files " + files[order[i]] + " and " + files[order[i + 1]] +
                       " lie at the same slice position (" + number_text(along[order[i]]) +
                       " mm along the normal): the folder holds a slice twice; remove the copy");
  std::vector<double> steps;
  for (size_t f = 0; f + 1 < files.size(); ++f) steps.push_back(along[f + 1] - along[f]);
  std::vector<double> sorted_steps = steps;
  std::nth_element(sorted_steps.begin(), sorted_steps.begin() + static_cast<long>(sorted_steps.size() / 2),
                   sorted_steps.end());
  const double typical = sorted_steps[sorted_steps.size() / 2];
  const double tolerance = std::max(0.01, 0.02 * std::abs(typical));
  for (size_t f = 0; f < steps.size(); ++f)
    if (std::abs(steps[f] - typical) > tolerance)
      throw InputError("the slices of this DICOM series are not evenly spaced: " + files[f] + " and " + files[f + 1] +
                       " lie " + number_text(std::abs(steps[f])) + " mm apart, most neighbours " +
                       number_text(std::abs(typical)) + " mm" +
                       (std::abs(steps[f]) > std::abs(typical) ? " (missing slices?)" : "") +
                       "; skelnav needs one spacing: export the series again, or resample it");
}

// The voxels of a scan whose header `info` is read.
template <class T>
Volume<T> read_voxels(const ImageInfo& info, const fs::path& path, const ReadOptions& options,
                      const RunContext& ctx) {
  require_scalar_3d(info);
  if (info.format == std::string(format_name(Format::kDicom))) {
    const DicomRequest req = dicom_request(path, options);
    const DicomFolder d = scan_dicom_folder(req.folder);
    const size_t chosen = select_series(d, req.series_uid);
    // Geometry from the series reader (headers only); voxels file by file straight
    // into the float volume, slice k = file k of GDCM's order (as ImageSeriesReader).
    const std::vector<std::string>& files = d.files[chosen];
    // GDCM reads a cine's frame time (ms) as its slice spacing (mm).
    if (const std::string cine = dicom_cine_frames(files.front()); !cine.empty())
      throw InputError(files.front() + " is a cine (time) series, not a volume: " + cine +
                       ", so its third axis is time, not space; skelnav needs a 3-D scan (a CT or MR series of "
                       "slices with positions)");
    Volume<T> v;
    v.geometry = info.geometry;
    v.voxels.resize(static_cast<size_t>(v.geometry.voxel_count()));
    const size_t per_file = v.voxels.size() / files.size();
    std::vector<Vec3> positions_mm(files.size());  // each file's ImagePositionPatient
    for (size_t f = 0; f < files.size(); ++f) {
      if (f % 8 == 0) ctx.report("reading DICOM series", static_cast<double>(f) / static_cast<double>(files.size()));
      auto io = itk::GDCMImageIO::New();
      io->LoadPrivateTagsOff();
      io->SetFileName(files[f]);
      check_dicom_payload(files[f]);
      try {
        io->ReadImageInformation();
        positions_mm[f] = {io->GetOrigin(0), io->GetOrigin(1), io->GetOrigin(2)};
        read_into(*io, v.voxels.data() + f * per_file, per_file, files[f]);
      } catch (const itk::ExceptionObject& e) {
        throw InputError("cannot read " + files[f] + " of DICOM series " + d.series[chosen].uid + ": " +
                         itk_message(e) + "; check that its files are complete");
      }
    }
    if (files.size() > 1) check_slice_positions(files, positions_mm, v.geometry);
    ctx.report("reading DICOM series", 1.0);
    return v;
  }
  const Format format = detect_file_format(path);
  if (format == Format::kNifti) check_nifti_payload(path);
  if (format == Format::kNrrd) check_nrrd_payload(path);
  if (format == Format::kMeta) {
    try {
      check_meta_payload(path);
    } catch (const itk::ExceptionObject& e) {
      throw InputError("cannot read " + path.string() + " as MetaImage: " + itk_message(e));
    }
  }
  Volume<T> v;
  v.geometry = info.geometry;
  v.voxels.resize(static_cast<size_t>(v.geometry.voxel_count()));
  auto io = make_io(format);
  io->SetFileName(path.string());
  try {
    io->ReadImageInformation();
    read_into(*io, v.voxels.data(), v.voxels.size(), path);
  } catch (const itk::ExceptionObject& e) {
    throw InputError("cannot read " + path.string() + " as " + format_name(format) + ": " + itk_message(e) +
                     "; check that the file is complete");
  }
  if (format == Format::kNifti) {
    const double added = nifti_header_fixes(path).intercept_added;
    if (added != 0)
      for (T& value : v.voxels) value = static_cast<T>(value - added);
    // ITK read them as 0; what the file holds is not a number (for read_labels, which refuses
    // float files, there are none).
    if constexpr (std::is_floating_point_v<T>)
      for (const int64_t at : nifti_non_finite_voxels(path)) v.voxels[static_cast<size_t>(at)] = std::numeric_limits<T>::quiet_NaN();
  }
  ctx.report("reading scan", 1.0);
  return v;
}

}  // namespace

ScalarVolume read_scan(const fs::path& path, const ReadOptions& options, const RunContext& ctx) {
  return read_voxels<float>(read_image_info(path, options), path, options, ctx);
}

ScanAndNotes read_scan_and_notes(const fs::path& path, const ReadOptions& options, const RunContext& ctx) {
  ImageInfo info = read_image_info(path, options);
  ScanAndNotes out{read_voxels<float>(info, path, options, ctx), std::move(info.notes)};
  return out;
}

GeometryAndNotes read_scan_geometry(const fs::path& path, const ReadOptions& options) {
  ImageInfo info = read_image_info(path, options);
  require_scalar_3d(info);
  return {info.geometry, std::move(info.notes)};
}

bool stores_integers(const ImageInfo& info) {
  return info.component_type.rfind("int", 0) == 0 || info.component_type.rfind("uint", 0) == 0;
}

bool may_exceed_float_integers(const ImageInfo& info) {
  const std::string& t = info.component_type;
  return t == "int32" || t == "uint32" || t == "int64" || t == "uint64";
}

LabelVolume read_labels(const fs::path& path, const ReadOptions& options, const RunContext& ctx) {
  const ImageInfo info = read_image_info(path, options);
  if (!stores_integers(info))
    throw InputError(path.string() + " stores " + info.component_type +
                     " values, not integer labels; read it as a scan, or save the labels as integers");
  return read_voxels<int64_t>(info, path, options, ctx);
}

// ---------------------------------------------------------------- 5. writing

std::string writable_volume_extensions() { return ".nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd"; }

namespace {

template <class T>
void write_itk(const Volume<T>& volume, const fs::path& path, Format format, const WriteOptions& options) {
  using Image = itk::Image<T, 3>;
  auto image = Image::New();
  typename Image::RegionType region;
  typename Image::SizeType size;
  typename Image::SpacingType spacing;
  typename Image::PointType origin;
  typename Image::DirectionType direction;
  const Geometry& g = volume.geometry;
  for (unsigned a = 0; a < 3; ++a) {
    size[a] = static_cast<itk::SizeValueType>(g.dims[a]);
    spacing[a] = g.spacing_mm[a];
    origin[a] = g.origin_mm[a];
    for (unsigned c = 0; c < 3; ++c) direction(a, c) = g.direction[3 * a + c];
  }
  region.SetSize(size);
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  // The writer reads our voxels where they are (no second scan-sized buffer and copy; it
  // does not write to them, so the const_cast is safe).
  image->GetPixelContainer()->SetImportPointer(const_cast<T*>(volume.voxels.data()),
                                               static_cast<itk::SizeValueType>(volume.voxels.size()), false);

  auto writer = itk::ImageFileWriter<Image>::New();
  writer->SetImageIO(make_io(format));
  writer->SetFileName(path.string());
  writer->SetInput(image);
  const std::string ext = lower(full_extension(path));
  writer->SetUseCompression(ext == ".nii" ? false : (ext == ".nii.gz" ? true : options.compress));
  try {
    writer->Update();
  } catch (const itk::ExceptionObject& e) {
    throw InputError("cannot write " + path.string() + ": " + itk_message(e) +
                     "; check that the folder is writable and has space");
  }
}

bool detached_header(const fs::path& path) {
  const std::string ext = lower(full_extension(path));
  return ext == ".nhdr" || ext == ".mhd";
}

}  // namespace

void check_writable_volume_path(const fs::path& path) {
  const Format format = format_of_extension(path);
  if (format == Format::kUnknown || format == Format::kDicom) {
    throw InputError("cannot write " + path.string() + ": unknown extension '" + full_extension(path) +
                     "'; use one of " + writable_volume_extensions());
  }
}

namespace {

template <class T>
void write_any(const Volume<T>& volume, const fs::path& path, const WriteOptions& options) {
  check_writable_volume_path(path);
  const Format format = format_of_extension(path);
  if (static_cast<int64_t>(volume.voxels.size()) != volume.geometry.voxel_count() || volume.voxels.empty()) {
    throw InputError("cannot write " + path.string() + ": the volume is empty or does not match its dims");
  }
  if (!detached_header(path)) {
    write_file_atomically(path, [&](const fs::path& temporary) { write_itk(volume, temporary, format, options); });
    return;
  }
  // Detached header (.nhdr/.mhd): the header names its data file, so both are written
  // under their final names in a private folder; the data file moves into place first,
  // the header last (through write_file_atomically), so a reader never sees a header
  // without complete data.
  const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
  write_file_atomically(path, [&](const fs::path& temporary_header) {
    const fs::path staging =
        parent / (".skelnav-staging-" + std::to_string(static_cast<long>(getpid())) + "-" + path.filename().string());
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    fs::create_directory(staging);
    try {
      const fs::path staged_header = staging / path.filename();
      write_itk(volume, staged_header, format, options);
      for (const auto& entry : fs::directory_iterator(staging)) {
        if (entry.path().filename() == path.filename()) continue;
        fs::rename(entry.path(), parent / entry.path().filename());
      }
      fs::rename(staged_header, temporary_header);
      fs::remove_all(staging, ignored);
    } catch (...) {
      fs::remove_all(staging, ignored);
      throw;
    }
  });
}

}  // namespace

void write_volume(const ScalarVolume& volume, const fs::path& path, const WriteOptions& options) {
  write_any(volume, path, options);
}

void write_volume(const MaskVolume& volume, const fs::path& path, const WriteOptions& options) {
  write_any(volume, path, options);
}

}  // namespace skelnav
