// Image reading and writing. Sections:
//   1. format detection and ITK header -> Geometry
//   2. (the payload of each file format: nrrd_header, nifti_payload, metaimage_payload)
//   3. header-only reading (read_image_info), NIfTI-2 and 4-D included
//   4. reading voxels (read_scan, read_labels): one volume, exact values
//   5. writing (write_volume), atomic, including detached-header formats
// DICOM folders live in dicom_series.cpp. ITK reads headers (geometry) here; voxels of NRRD,
// NIfTI and MetaImage are read by skelnav (voxel_stream.hpp), DICOM pixels by GDCM.
//
// The ImageIO of each format is created explicitly (no reliance on ITK's factory
// registration), so only the formats we document are ever read or written.

#include "skelnav/io/image_io.hpp"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/huge_pages.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/io/atomic_file.hpp"
#include "skelnav/io/dicom_series.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/itk_types.hpp"
#include "skelnav/io/library_quiet.hpp"
#include "skelnav/io/metaimage_header_check.hpp"
#include "skelnav/io/metaimage_payload.hpp"
#include "skelnav/io/nifti_geometry_check.hpp"
#include "skelnav/io/nifti_payload.hpp"
#include "skelnav/io/nrrd_header.hpp"
#include "skelnav/io/scan_slabs.hpp"
#include "skelnav/io/voxel_stream.hpp"

// ITK (private to io/)
#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

namespace skelnav {
namespace {

namespace fs = std::filesystem;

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

Format format_of_extension(const fs::path& path) {
  const std::string ext = lowered_full_extension(path);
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

void require_exists(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError("input " + path.string() + " does not exist; check the path (skelnav reads " +
                     kReadableFormats + ")");
  }
}

// ---------------------------------------------------------------- 2. payloads

// A header ITK can read in place of the file's own (a NIfTI-2's fields as NIfTI-1, a 4-D
// NRRD's first three axes), in a temporary file with the given extension.
class ShadowHeader {
 public:
  ShadowHeader(const std::string& bytes, const std::string& extension) {
    std::string name = (fs::temp_directory_path() / ("skelnav-header-XXXXXX" + extension)).string();
    const int fd = ::mkstemps(name.data(), static_cast<int>(extension.size()));
    if (fd < 0) throw InputError("cannot read this file: no temporary file can be made in " +
                                 fs::temp_directory_path().string() + "; set TMPDIR to a writable folder");
    path_ = name;
    const bool ok = ::write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size());
    ::close(fd);
    if (!ok) throw InputError("cannot read this file: the temporary folder is full; free space or set TMPDIR");
  }
  ~ShadowHeader() {
    std::error_code ignored;
    fs::remove(path_, ignored);
  }
  ShadowHeader(const ShadowHeader&) = delete;
  ShadowHeader& operator=(const ShadowHeader&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// ---------------------------------------------------------------- 3. header only

std::string sizes_text(const std::vector<int64_t>& sizes) {
  std::string t;
  for (size_t a = 0; a < sizes.size(); ++a) t += (a ? " x " : "") + std::to_string(sizes[a]);
  return t;
}

// Volumes along the axes past the third (1 for a 3-D file).
int64_t volume_count(const ImageInfo& info) {
  int64_t n = 1;
  for (size_t a = 3; a < info.sizes.size(); ++a) n *= info.sizes[a];
  return n;
}

// The 4-D note, or a refusal of a --volume the file does not have.
void choose_volume(ImageInfo& info, const ReadOptions& options) {
  const int64_t volumes = volume_count(info);
  const std::string what = info.path.string();
  if (options.volume >= volumes || options.volume < -1)
    throw InputError("--volume " + std::to_string(options.volume) + ": " + what + " holds " + std::to_string(volumes) +
                     (volumes == 1 ? " volume (it is 3-D): pass --volume 0 or leave it out"
                                   : " volumes (" + sizes_text(info.sizes) + "): pass --volume 0 to " +
                                         std::to_string(volumes - 1)));
  if (volumes > 1 && options.volume == -1)
    info.notes.push_back("note: " + info.path.filename().string() + " is " + std::to_string(info.dimension) + "-D (" +
                         sizes_text(info.sizes) + "): its first volume (0 of " + std::to_string(volumes) +
                         ") is read; pass --volume N (0 to " + std::to_string(volumes - 1) + ") to choose another");
  else if (volumes > 1)
    info.notes.push_back("note: volume " + std::to_string(options.volume) + " of " + std::to_string(volumes) + " (0 to " +
                         std::to_string(volumes - 1) + ") of the " + std::to_string(info.dimension) + "-D " +
                         info.path.filename().string() + " is read");
}

std::string scaling_text(double slope, double intercept) {
  if (slope == 1 && intercept == 0) return "as stored";
  return "as stored x " + number_text(slope) + " + " + number_text(intercept) + " (scl_slope, scl_inter)";
}

}  // namespace

ImageInfo read_image_info(const fs::path& path, const ReadOptions& options) {
  detail::silence_library_warnings();
  require_exists(path);
  const bool folder = fs::is_directory(path);
  if (!folder && !fs::is_regular_file(path))  // (opening a FIFO would block forever)
    throw InputError("cannot read " + path.string() + ": it is not a regular file (a pipe or a device); give a scan "
                     "file or a DICOM folder");
  const Format format = folder ? Format::kDicom : detect_file_format(path);
  if (format == Format::kDicom) {
    ImageInfo info = detail::read_dicom_info(path, options);
    choose_volume(info, options);
    return info;
  }
  ImageInfo info;
  info.path = path;
  info.format = format_name(format);
  NiftiLayout nifti;
  std::optional<PayloadSource> nrrd;
  NrrdShadow nrrd_4d;
  std::optional<ShadowHeader> shadow;
  if (format == Format::kNrrd) {
    info.notes = check_nrrd_header(path);
    nrrd = nrrd_payload_source(path);  // its fields refused in our words before ITK sees them
    nrrd_4d = nrrd_3d_shadow(path);
    if (!nrrd_4d.text.empty()) shadow.emplace(nrrd_4d.text, ".nhdr");
  }
  if (format == Format::kNifti) require_possible_nifti_geometry(path);  // (before ITK: it aborts on a NaN)
  if (format == Format::kMeta) require_sane_metaimage_header(path);  // (before MetaIO: it aborts or spins)
  if (format == Format::kNifti) nifti = nifti_layout(path);
  if (format == Format::kNifti) {
    if (nifti.version == 2) info.format = "NIfTI-2";
    const std::vector<unsigned char> header = nifti1_header_for_itk(path);
    if (!header.empty()) shadow.emplace(std::string(header.begin(), header.end()), ".nii");
  }
  const fs::path header_path = shadow ? shadow->path() : path;
  auto io = make_io(format);
  io->SetFileName(header_path.string());
  try {
    if (!io->CanReadFile(header_path.c_str())) {
      throw InputError("cannot read " + path.string() + ": it is not a valid " + format_name(format) +
                       " file; check that it is complete and has the right extension");
    }
    io->ReadImageInformation();
  } catch (const itk::ExceptionObject&) {
    // ITK's "orthonormal direction cosines" says neither what is wrong nor what to do.
    if (format == Format::kNifti)
      if (const std::string problem = nifti_sform_problem(path); !problem.empty()) throw InputError(problem);
    throw InputError("cannot read " + path.string() + ": its " + format_name(format) +
                     " header cannot be read (a damaged or unsupported header: check its fields, e.g. the sizes, "
                     "spacings and directions, against the format's specification, or export the scan again)");
  }
  info.dimension = static_cast<int>(io->GetNumberOfDimensions());
  for (unsigned a = 0; a < io->GetNumberOfDimensions(); ++a)
    info.sizes.push_back(static_cast<int64_t>(io->GetDimensions(a)));
  info.geometry = geometry_of(*io);
  info.component_type = detail::component_name(io->GetComponentType());
  info.components = static_cast<int>(io->GetNumberOfComponents());
  info.values = "as stored";
  if (format == Format::kNifti) {
    // ITK 5.2 reads a NIfTI-2 as its NIfTI-1 shadow: sizes and type come from the file itself.
    info.dimension = static_cast<int>(nifti.dims.size());
    info.sizes = nifti.dims;
    for (int a = 0; a < 3; ++a) info.geometry.dims[a] = a < info.dimension ? nifti.dims[static_cast<size_t>(a)] : 1;
    info.component_type = stored_type_name(nifti.source.type);
    info.components = 1;
    info.values = scaling_text(nifti.slope, nifti.intercept);
    const NiftiHeaderFixes fixes = nifti_header_fixes(path);
    info.geometry.origin_mm = info.geometry.origin_mm * fixes.origin_to_mm;
    // ITK reads a spacing of 0 or NaN as 1 mm: every length would be made up.
    for (int a = 0; a < 3; ++a)
      if (fixes.pixdim_missing[a] && info.geometry.spacing_mm[a] == 1.0 && info.geometry.dims[a] > 1)
        throw InputError(path.string() + " gives no voxel spacing along axis " + std::to_string(a) +
                         " (pixdim[" + std::to_string(a + 1) + "] is 0 or NaN); fix its header");
  }
  if (nrrd && info.components == 1) info.component_type = stored_type_name(nrrd->type);
  if (!nrrd_4d.sizes.empty()) {
    info.sizes = nrrd_4d.sizes;
    info.dimension = static_cast<int>(nrrd_4d.sizes.size());
  }
  choose_volume(info, options);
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
  for (int a = 0; a < 3; ++a) {
    if (info.geometry.dims[a] < 2) {
      throw InputError(what + " has a single voxel along axis " + std::to_string(a) +
                       " (a 2-D image); skelnav needs a 3-D volume with at least 2 voxels per axis");
    }
  }
  // Dims whose product overflows (a damaged header) would wrap every size computed from them.
  int64_t voxels = 1;
  for (int a = 0; a < 3; ++a)
    if (__builtin_mul_overflow(voxels, info.geometry.dims[a], &voxels) || voxels > (int64_t{1} << 40))
      throw InputError(what + " has dims " + std::to_string(info.geometry.dims[0]) + " x " +
                       std::to_string(info.geometry.dims[1]) + " x " + std::to_string(info.geometry.dims[2]) +
                       ": more than 2^40 voxels, which no scan has; the header is damaged: export the scan again");
  for (int a = 0; a < 3; ++a) {
    if (!(info.geometry.spacing_mm[a] > 0) || !std::isfinite(info.geometry.spacing_mm[a])) {
      throw InputError(what + " has an invalid voxel spacing along axis " + std::to_string(a) +
                       "; fix its header");
    }
  }
}

// Stored values to T, scaled (labels: exact, and a scaling must give integers).
void convert(const PayloadSource& s, const unsigned char* raw, float* dst, uint64_t n, double slope,
             double intercept) {
  convert_stored(s.type, raw, dst, n, slope, intercept);
}

void convert(const PayloadSource& s, const unsigned char* raw, int64_t* dst, uint64_t n, double slope,
             double intercept) {
  convert_stored(s.type, raw, dst, n, s.what);
  if (slope == 1 && intercept == 0) return;
  for (uint64_t i = 0; i < n; ++i) {
    const double v = static_cast<double>(dst[i]) * slope + intercept;
    if (v != std::floor(v) || !(std::abs(v) < 9e18))
      throw InputError(s.what + " scales its values (scl_slope " + number_text(slope) + ", scl_inter " +
                       number_text(intercept) + ") to non-integers such as " + number_text(v) +
                       ": they are not labels; read it as a scan, or save the labels unscaled");
    dst[i] = static_cast<int64_t>(v);
  }
}

// Where the chosen volume's values lie in the file `info` describes (not DICOM), and their scaling.
struct VolumePayload {
  PayloadSource source;
  double slope = 1, intercept = 0;
  uint64_t first = 0, count = 0;  // the chosen volume's values
};

VolumePayload volume_payload(const ImageInfo& info, const fs::path& path, const ReadOptions& options) {
  const Format format = detect_file_format(path);
  VolumePayload p;
  if (format == Format::kNrrd) {
    p.source = nrrd_payload_source(path);
  } else if (format == Format::kNifti) {
    const NiftiLayout layout = nifti_layout(path);
    p.source = layout.source;
    p.slope = layout.slope;
    p.intercept = layout.intercept;
  } else {
    try {
      p.source = metaimage_payload_source(path);
    } catch (const itk::ExceptionObject&) {
      throw InputError("cannot read " + path.string() + ": its MetaImage header cannot be read (check its NDims, "
                       "DimSize, ElementType and ElementDataFile lines, or export the scan again)");
    }
  }
  p.count = static_cast<uint64_t>(info.geometry.voxel_count());
  if (p.source.values != p.count * static_cast<uint64_t>(volume_count(info)))
    throw InputError("cannot read " + path.string() + ": its header's sizes (" + sizes_text(info.sizes) +
                     ") do not match its voxel count " + std::to_string(p.source.values) + "; fix the header");
  p.first = static_cast<uint64_t>(std::max<int64_t>(options.volume, 0)) * p.count;
  return p;
}

bool is_dicom(const ImageInfo& info) { return info.format == std::string(format_name(Format::kDicom)); }

// The values of payload `p` (a volume of grid g) as T, slab by slab.
template <class T>
void read_payload_slabs(const VolumePayload& p, const Geometry& g, int64_t per_slab, const std::string& stage,
                        const SlabVisitor<T>& visit, const RunContext& ctx) {
  const int64_t slice = g.dims[0] * g.dims[1];
  std::vector<T> converted;
  // (One slab's values, filled anew a slab: on huge pages, faulted in 2 MB at a time; the room
  // made before any data has arrived bounded as the reader's own.)
  reserve_on_huge_pages(converted, static_cast<size_t>(std::min<uint64_t>(
                                       {static_cast<uint64_t>(per_slab * slice), p.count, kMaxRoomBeforeDataBytes / sizeof(T)})));
  read_payload_pieces(p.source, p.first, p.count, static_cast<uint64_t>(per_slab * slice),
                      [&](const unsigned char* values, uint64_t first, uint64_t n) {
                        converted.resize(static_cast<size_t>(n));
                        convert(p.source, values, converted.data(), n, p.slope, p.intercept);
                        const int64_t k0 = static_cast<int64_t>(first - p.first) / slice;
                        visit(k0, static_cast<int64_t>(n) / slice, converted.data());
                        ctx.report(stage, static_cast<double>(first - p.first + n) / static_cast<double>(p.count));
                      },
                      ctx.threads);
}

// The chosen volume's values as T, slab by slab (scan_slabs.hpp).
template <class T>
void read_voxel_slabs(const ImageInfo& info, const ReadOptions& options, int64_t slab_slices,
                      const std::string& stage, const SlabVisitor<T>& visit, const RunContext& ctx) {
  require_scalar_3d(info);
  const Geometry& g = info.geometry;
  const int64_t per_slab = std::clamp<int64_t>(slab_slices, 1, g.dims[2]);
  if (is_dicom(info)) {  // (a slab's files at a time)
    if constexpr (std::is_same_v<T, float>) detail::read_dicom_voxel_slabs(info, per_slab, visit, ctx);
    else detail::read_dicom_label_slabs(info, per_slab, visit, ctx);
    return;
  }
  read_payload_slabs<T>(volume_payload(info, info.path, options), g, per_slab, stage, visit, ctx);
}

// The voxels of a scan whose header `info` is read: the chosen volume only.
template <class T>
Volume<T> read_voxels(const ImageInfo& info, const ReadOptions& options, const RunContext& ctx) {
  require_scalar_3d(info);
  if (is_dicom(info)) {
    if constexpr (std::is_same_v<T, float>) return detail::read_dicom_voxels(info, ctx);
    else return detail::read_dicom_labels(info, ctx);
  }
  const VolumePayload p = volume_payload(info, info.path, options);
  Volume<T> v;
  v.geometry = info.geometry;
  // In slabs: the stored bytes are never held whole beside the values. Sizes a header claims
  // are not trusted for an allocation: a raw payload's size is checked before its first slab;
  // a compressed one's only at its end, so its values grow with the data that arrives.
  const size_t total = static_cast<size_t>(p.count);
  const bool checked = p.source.encoding == PayloadEncoding::kRaw;
  RunContext threads_only;  // (the progress is reported once, at the end)
  threads_only.threads = ctx.threads;
  read_payload_slabs<T>(p, info.geometry, default_slab_slices(info.geometry), "reading scan",
                        [&](int64_t, int64_t slices, const T* values) {
                          const size_t n = static_cast<size_t>(slices * info.geometry.dims[0] * info.geometry.dims[1]);
                          const size_t need = v.voxels.size() + n;
                          if (need > v.voxels.capacity())
                            v.voxels.reserve(checked ? total : std::min(total, std::max(need, 2 * v.voxels.capacity())));
                          v.voxels.insert(v.voxels.end(), values, values + n);
                        }, threads_only);
  ctx.report("reading scan", 1.0);
  return v;
}

}  // namespace

ScalarVolume read_scan(const fs::path& path, const ReadOptions& options, const RunContext& ctx) {
  return read_voxels<float>(read_image_info(path, options), options, ctx);
}

ScanAndNotes read_scan_and_notes(const fs::path& path, const ReadOptions& options, const RunContext& ctx) {
  ImageInfo info = read_image_info(path, options);
  ScanAndNotes out{read_voxels<float>(info, options, ctx), std::move(info.notes)};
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
  return read_voxels<int64_t>(info, options, ctx);
}

namespace {

int64_t slab_slices_of(const SlabReadOptions& slabs, const ImageInfo& info) {
  return slabs.slab_slices > 0 ? slabs.slab_slices : default_slab_slices(info.geometry);
}

}  // namespace

bool read_small_integer_slabs(const ImageInfo& info, const ReadOptions& options, const SlabReadOptions& slabs,
                              const StoredSlabVisitor& visit, const RunContext& ctx) {
  if (is_dicom(info)) return false;
  require_scalar_3d(info);
  const VolumePayload p = volume_payload(info, info.path, options);
  const StoredType t = p.source.type;
  const bool small = t == StoredType::kUint8 || t == StoredType::kInt8 || t == StoredType::kUint16 ||
                     t == StoredType::kInt16;
  if (!small || p.slope != 1 || p.intercept != 0) return false;
  const Geometry& g = info.geometry;
  const int64_t slice = g.dims[0] * g.dims[1];
  const int64_t per_slab = std::clamp<int64_t>(slab_slices_of(slabs, info), 1, g.dims[2]);
  read_payload_pieces(p.source, p.first, p.count, static_cast<uint64_t>(per_slab * slice),
                      [&](const unsigned char* values, uint64_t first, uint64_t n) {
                        const int64_t k0 = static_cast<int64_t>(first - p.first) / slice;
                        visit(k0, static_cast<int64_t>(n) / slice, t, values);
                        ctx.report(slabs.stage, static_cast<double>(first - p.first + n) / static_cast<double>(p.count));
                      },
                      ctx.threads);
  return true;
}

int64_t default_slab_slices(const Geometry& g) {
  constexpr int64_t kSlabVoxels = int64_t{1} << 22;  // 4M: 16 MB of floats, a few ms of work
  return std::clamp<int64_t>(kSlabVoxels / std::max<int64_t>(g.dims[0] * g.dims[1], 1), 1, std::max<int64_t>(g.dims[2], 1));
}


void read_scan_slabs(const ImageInfo& info, const ReadOptions& options, const SlabReadOptions& slabs,
                     const SlabVisitor<float>& visit, const RunContext& ctx) {
  read_voxel_slabs<float>(info, options, slab_slices_of(slabs, info), slabs.stage, visit, ctx);
}

void read_label_slabs(const ImageInfo& info, const ReadOptions& options, const SlabReadOptions& slabs,
                      const SlabVisitor<int64_t>& visit, const RunContext& ctx) {
  if (!stores_integers(info))
    throw InputError(info.path.string() + " stores " + info.component_type +
                     " values, not integer labels; read it as a scan, or save the labels as integers");
  read_voxel_slabs<int64_t>(info, options, slab_slices_of(slabs, info), slabs.stage, visit, ctx);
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
  const std::string ext = lowered_full_extension(path);
  writer->SetUseCompression(ext == ".nii" ? false : (ext == ".nii.gz" ? true : options.compress));
  try {
    writer->Update();
  } catch (const itk::ExceptionObject&) {
    throw InputError("cannot write " + path.string() + ": the file cannot be written; check that the folder exists, "
                     "is writable and has space");
  }
}

bool detached_header(const fs::path& path) {
  const std::string ext = lowered_full_extension(path);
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
  // Detached header (.nhdr/.mhd): the header names its data file (atomic_file.hpp).
  write_detached_atomically(path, [&](const fs::path& staged_header) { write_itk(volume, staged_header, format, options); });
}

}  // namespace

void write_volume(const ScalarVolume& volume, const fs::path& path, const WriteOptions& options) {
  write_any(volume, path, options);
}

void write_volume(const MaskVolume& volume, const fs::path& path, const WriteOptions& options) {
  write_any(volume, path, options);
}

void write_volume(const Volume<int16_t>& volume, const fs::path& path, const WriteOptions& options) {
  write_any(volume, path, options);
}

}  // namespace skelnav
