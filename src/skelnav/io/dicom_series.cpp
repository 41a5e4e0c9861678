// DICOM folders and series. Sections:
//   1. the folder: its series (dicom_series_listing.hpp) and the one to read
//   2. the header (read_dicom_info)
//   3. the voxels: files decoded in parallel, checked, rescaled (whole, or slab by slab)

#include "skelnav/io/dicom_series.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/core/freed_memory_reuse.hpp"
#include "skelnav/core/huge_pages.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/io/dicom_cine.hpp"
#include "skelnav/io/dicom_length_check.hpp"
#include "skelnav/io/dicom_payload.hpp"
#include "skelnav/io/dicom_series_listing.hpp"
#include "skelnav/io/gdcm_probe.hpp"
#include "skelnav/io/openjpeg_threads.hpp"
#include "skelnav/io/itk_types.hpp"
#include "skelnav/io/library_quiet.hpp"

// ITK (private to io/)
#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageSeriesReader.h>

// GDCM (private to io/)
#include <gdcmImage.h>
#include <gdcmImageHelper.h>
#include <gdcmImageReader.h>

namespace skelnav::detail {
namespace {

namespace fs = std::filesystem;
using FloatImage = itk::Image<float, 3>;

// ---------------------------------------------------------------- 1. the folder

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

struct DicomFolder {
  fs::path folder;
  std::vector<DicomSeriesInfo> series;           // most slices first
  std::vector<std::vector<std::string>> files;   // parallel to series, sorted along the normal
  std::vector<std::vector<Vec3>> positions_mm;   // parallel to files (ListedDicomSeries::positions_mm)
};

DicomFolder scan_dicom_folder(const fs::path& folder) {
  DicomFolder result;
  result.folder = folder;
  // Every file's element lengths against its size before GDCM reads it (dicom_length_check.hpp),
  // over all cores; a file that is not safe to hand GDCM (a text or XML file beside the slices)
  // is left out. A file that claims to be DICOM and is not safe stops the read: the first one
  // by name, for any thread count.
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  std::vector<char> safe(files.size());
  std::vector<std::exception_ptr> refused(files.size());
  const RunContext all_cores;
  parallel_for(all_cores, 0, static_cast<int64_t>(files.size()), [&](int64_t f) {
    try {
      safe[static_cast<size_t>(f)] = dicom_folder_file_is_safe(files[static_cast<size_t>(f)]);
    } catch (...) {
      refused[static_cast<size_t>(f)] = std::current_exception();
    }
  });
  for (const std::exception_ptr& e : refused)
    if (e) std::rethrow_exception(e);
  std::vector<std::string> slices;
  for (size_t f = 0; f < files.size(); ++f)
    if (safe[f]) slices.push_back(std::move(files[f]));
  // Headers only (the pixel data are read once, by the voxel read).
  std::vector<ListedDicomSeries> listed = list_dicom_series(slices, all_cores.thread_count());
  // Most slices first; ties keep GDCM's order (stable).
  std::stable_sort(listed.begin(), listed.end(),
                   [](const ListedDicomSeries& a, const ListedDicomSeries& b) { return a.files.size() > b.files.size(); });
  for (ListedDicomSeries& s : listed) {
    DicomSeriesInfo info;
    info.gdcm_id = s.gdcm_id;
    info.uid = s.uid.empty() ? s.gdcm_id : s.uid;
    info.slices = static_cast<int64_t>(s.files.size());
    info.description = s.description;
    info.modality = s.modality;
    result.series.push_back(std::move(info));
    result.files.push_back(std::move(s.files));
    result.positions_mm.push_back(std::move(s.positions_mm));
  }
  return result;
}

// Index of the series to read in a scanned folder.
size_t select_series(const DicomFolder& d, const std::string& wanted) {
  if (d.series.empty()) {
    throw InputError("no DICOM series found in folder " + d.folder.string() +
                     ": none of its files is a DICOM image slice (CT, MR, RT dose) that can be parsed; pass a folder that "
                     "holds the .dcm files of one scan (or a NIfTI/NRRD/MetaImage file)");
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
  require_dicom_lengths_within_file(path);  // (before GDCM: it allocates what a length claims)
  require_gdcm_survives(path);
  // One DICOM file: the series holding it, in its folder.
  auto io = itk::GDCMImageIO::New();
  io->SetFileName(path.string());
  std::string uid;
  try {
    io->ReadImageInformation();
    std::string value;
    if (io->GetValueFromTag("0020|000e", value)) uid = trimmed_text(value);
  } catch (const itk::ExceptionObject&) {
    throw InputError("cannot read DICOM file " + path.string() + ": its header cannot be parsed (a damaged or "
                     "incomplete file, or not DICOM); copy it again, or pass the folder that holds the series");
  }
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  return {folder, options.series_uid.empty() ? uid : options.series_uid};
}

// ---------------------------------------------------------------- 2. the header

// A tag's value, trimmed; empty when absent.
std::string tag_value(itk::GDCMImageIO& io, const char* tag) {
  std::string value;
  return io.GetValueFromTag(tag, value) ? trimmed_text(value) : std::string();
}

// DoseGridScaling of an RT dose (Gy per stored unit), from the Modality and DoseGridScaling
// texts; 1 for anything else.
double dose_scaling(const std::string& modality, const std::string& scaling) {
  if (modality != "RTDOSE") return 1;
  char* end = nullptr;
  const double v = std::strtod(scaling.c_str(), &end);
  return !scaling.empty() && end != scaling.c_str() && std::isfinite(v) && v != 0 ? v : 1;
}

std::string values_of(const std::string& modality, double dose) {
  if (modality == "CT") return "HU (CT: RescaleSlope/Intercept applied)";
  if (modality == "RTDOSE")
    return dose != 1 ? "Gy (RT dose: DoseGridScaling " + number_text(dose) + " applied)" : "dose as stored (RT dose)";
  if (modality == "MR") return "as stored, rescale applied (MR: no unit)";
  return "as stored, rescale applied" + (modality.empty() ? std::string() : " (" + modality + ")");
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

}  // namespace

ImageInfo read_dicom_info(const fs::path& path, const ReadOptions& options) {
  silence_library_warnings();
  ImageInfo info;
  info.path = path;
  info.format = "DICOM series";
  const DicomRequest req = dicom_request(path, options);
  const DicomFolder d = scan_dicom_folder(req.folder);
  const size_t chosen = select_series(d, req.series_uid);
  info.series = d.series;
  info.selected_uid = d.series[chosen].gdcm_id;
  info.series_files = d.files[chosen];
  const std::vector<std::string>& files = d.files[chosen];
  // Guards GDCM's asserts (a file cut in its preamble) before the series reader parses it.
  check_dicom_payload(files.front());
  if (files.size() > 1) check_dicom_payload(files.back());
  require_gdcm_survives(files.front());
  if (files.size() > 1) require_gdcm_survives(files.back());
  auto io = itk::GDCMImageIO::New();
  io->LoadPrivateTagsOff();
  auto reader = itk::ImageSeriesReader<FloatImage>::New();
  reader->SetImageIO(io);
  reader->SetFileNames(files);
  try {
    reader->UpdateOutputInformation();
  } catch (const itk::ExceptionObject&) {
    throw InputError("cannot read DICOM series " + d.series[chosen].uid + " in " + req.folder.string() +
                     ": the headers of its files cannot be parsed (damaged files, or slices of different sizes); "
                     "export the series again");
  }
  info.geometry = geometry_of(reader->GetOutput());
  info.dimension = files.size() > 1 || info.geometry.dims[2] > 1 ? 3 : 2;
  info.sizes.assign(info.geometry.dims.begin(), info.geometry.dims.begin() + info.dimension);
  const double dose = dose_scaling(tag_value(*io, "0008|0060"), tag_value(*io, "3004|000e"));
  info.component_type = dose != 1 ? "float32" : component_name(io->GetComponentType());
  info.components = static_cast<int>(io->GetNumberOfComponents());
  info.values = values_of(tag_value(*io, "0008|0060"), dose);
  if (const std::string cine = dicom_cine_frames(files.front()); !cine.empty())
    info.notes.push_back("note: a cine (time) series, not a volume: " + cine + "; its spacing along k is a time");
  else if (files.size() > 1)
    // Before anything is shown: a missing or doubled slice makes GDCM's spacing a false one.
    if (const std::vector<Vec3>& positions_mm = d.positions_mm[chosen]; !positions_mm.empty())
      check_slice_positions(files, positions_mm, info.geometry);
  return info;
}

// ---------------------------------------------------------------- 3. the voxels

namespace {

// A data element's text (a DS, CS... value), trimmed; empty when absent.
std::string element_text(const gdcm::DataSet& ds, uint16_t group, uint16_t element) {
  const gdcm::Tag tag(group, element);
  if (!ds.FindDataElement(tag)) return {};
  const gdcm::ByteValue* value = ds.GetDataElement(tag).GetByteValue();
  return value ? trimmed_text(std::string(value->GetPointer(), value->GetLength())) : std::string();
}

std::optional<StoredType> stored_type_of(const gdcm::PixelFormat& pf) {
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8: return StoredType::kUint8;
    case gdcm::PixelFormat::INT8: return StoredType::kInt8;
    case gdcm::PixelFormat::UINT16: return StoredType::kUint16;
    case gdcm::PixelFormat::INT16: return StoredType::kInt16;
    case gdcm::PixelFormat::UINT32: return StoredType::kUint32;
    case gdcm::PixelFormat::INT32: return StoredType::kInt32;
    case gdcm::PixelFormat::UINT64: return StoredType::kUint64;
    case gdcm::PixelFormat::INT64: return StoredType::kInt64;
    case gdcm::PixelFormat::FLOAT32: return StoredType::kFloat32;
    case gdcm::PixelFormat::FLOAT64: return StoredType::kFloat64;
    default: return std::nullopt;  // (12-bit packed, single bit, 16-bit float)
  }
}

// One file of a series into its slab (n values), returning its ImagePositionPatient. GDCM
// parses and decodes the file once (ITK's image IO parsed it twice); the values are then
// rescaled here as ITK would: stored * RescaleSlope + RescaleIntercept in double (HU for CT),
// times DoseGridScaling for an RT dose.
template <class T>
Vec3 read_file(const std::string& file, T* dst, size_t n) {
  const DicomPixelFacts facts = check_dicom_payload(file);
  const auto undecodable = [&] {
    return InputError("cannot read " + file + ": the DICOM library could not decode its pixel data (damaged, cut, or "
                      "a compression it does not know); check that the file is complete, or export the series again "
                      "uncompressed");
  };
  gdcm::ImageReader reader;
  reader.SetFileName(file.c_str());
  if (!reader.Read()) throw undecodable();
  const gdcm::Image& image = reader.GetImage();
  const unsigned* dims = image.GetDimensions();
  size_t count = 1;
  for (unsigned a = 0; a < image.GetNumberOfDimensions(); ++a) count *= dims[a];
  const gdcm::PixelFormat pf = image.GetPixelFormat();
  if (count != n || pf.GetSamplesPerPixel() != 1)
    throw InputError("cannot read " + file + ": it holds " + std::to_string(count) + " voxels of " +
                     std::to_string(pf.GetSamplesPerPixel()) + " components where " + std::to_string(n) +
                     " scalars were expected; every file of a series must have the same size: remove the odd file");
  const std::optional<StoredType> type = stored_type_of(pf);
  if (!type)
    throw InputError("cannot read " + file + ": its pixel type " + std::string(pf.GetScalarTypeAsString()) +
                     " is not one skelnav reads; convert the series to 8-32 bit integers");
  // One buffer a thread, kept across files: a fresh one per file costs a page fault every 4 KB.
  thread_local std::vector<unsigned char> raw;
  raw.resize(static_cast<size_t>(image.GetBufferLength()));
  if (raw.size() != n * stored_type_bytes(*type))
    throw InputError("cannot read " + file + ": its pixel data size does not match its Rows x Columns; the file is "
                     "damaged: export the series again");
  if (!image.GetBuffer(reinterpret_cast<char*>(raw.data()))) throw undecodable();
  if (facts.big_endian_32 && stored_type_bytes(*type) == 4)
    for (size_t at = 0; at + 4 <= raw.size(); at += 4) {
      std::swap(raw[at], raw[at + 2]);
      std::swap(raw[at + 1], raw[at + 3]);
    }
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const double dose = dose_scaling(element_text(ds, 0x0008, 0x0060), element_text(ds, 0x3004, 0x000e));
  const double slope = image.GetSlope(), intercept = image.GetIntercept();
  if constexpr (std::is_same_v<T, float>) {
    convert_stored(*type, raw.data(), dst, n, slope * dose, intercept * dose);
  } else {
    if (dose != 1)
      throw InputError(file + " is an RT dose with DoseGridScaling " + number_text(dose) +
                       ": its values are doses, not integer labels; read it as a scan");
    convert_stored(*type, raw.data(), dst, n, file);
    if (slope != 1 || intercept != 0) {
      if (slope != std::round(slope) || intercept != std::round(intercept))
        throw InputError(file + " has RescaleSlope " + number_text(slope) + " and RescaleIntercept " +
                         number_text(intercept) + ": its values are not whole numbers, not labels; read it as a scan");
      const auto s = static_cast<int64_t>(slope), i = static_cast<int64_t>(intercept);
      for (size_t v = 0; v < n; ++v) dst[v] = dst[v] * s + i;
    }
  }
  const double* origin = image.GetOrigin();
  return {origin[0], origin[1], origin[2]};
}

// What every read of a series checks and sets before its first file.
void start_series(const ImageInfo& info) {
  silence_library_warnings();
  const std::vector<std::string>& files = info.series_files;  // (the folder is not sorted twice)
  if (files.empty()) throw InputError("no DICOM files to read in " + info.path.string());
  // GDCM reads a cine's frame time (ms) as its slice spacing (mm).
  if (const std::string cine = dicom_cine_frames(files.front()); !cine.empty())
    throw InputError(files.front() + " is a cine (time) series, not a volume: " + cine +
                     ", so its third axis is time, not space; skelnav needs a 3-D scan (a CT or MR series of "
                     "slices with positions)");
  // As ITK's DICOM reader sets it (a global of GDCM, set before any thread reads): the rescale
  // applied whatever the modality.
  gdcm::ImageHelper::SetForceRescaleInterceptSlope(true);
  // (GDCM and its decoders allocate and free buffers of 0.5-4 MB for every file: with this, `skelnav
  // info` on the chest CT went from 2.13 s to 0.72 s, with the buffer a thread in read_file and the
  // volume on huge pages.)
  keep_freed_memory_for_reuse();
}

// Files [first, last) of the series decoded over ctx's threads, file f into dst + (f - first) *
// per_file (the same values for any thread count), its ImagePositionPatient into positions_mm[f].
// The calling thread reports progress (of all `files`); file 0, when in the range, is read alone
// first (GDCM's globals set up). Rethrows the problem of the first file that had one.
template <class T>
void decode_files(const std::vector<std::string>& files, size_t first, size_t last, T* dst, size_t per_file,
                  std::vector<Vec3>& positions_mm, GdcmSeriesProbe& probe, const RunContext& ctx) {
  std::vector<std::exception_ptr> errors(last - first);
  std::atomic<size_t> next{first};
  std::atomic<bool> cancelled{false};
  const auto decode = [&](size_t f) {
    probe.require_survived(f);  // (before this process's GDCM parses it)
    positions_mm[f] = read_file(files[f], dst + (f - first) * per_file, per_file);
  };
  auto work = [&] {
    for (size_t f; !cancelled && (f = next++) < last;) {
      try {
        decode(f);
      } catch (...) {
        errors[f - first] = std::current_exception();
      }
    }
  };
  if (first == 0) {
    try {
      decode(0);
    } catch (...) {
      errors[0] = std::current_exception();
    }
    next = 1;
  }
  const int threads = std::max(1, std::min<int>(ctx.thread_count(), static_cast<int>(last - first)));
  const OpenJpegYieldsToFileThreads one_openjpeg_thread_a_file(threads > 1);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  std::exception_ptr cancel;
  for (size_t f; !cancelled && (f = next++) < last;) {
    try {
      ctx.report("reading DICOM series", static_cast<double>(f) / static_cast<double>(files.size()));
      decode(f);
    } catch (const Cancelled&) {
      cancel = std::current_exception();
      cancelled = true;
    } catch (...) {
      errors[f - first] = std::current_exception();
    }
  }
  for (std::thread& t : pool) t.join();
  if (cancel) std::rethrow_exception(cancel);
  for (const std::exception_ptr& e : errors)  // the first file's problem, whatever the threads
    if (e) std::rethrow_exception(e);
}

template <class T>
Volume<T> read_series(const ImageInfo& info, const RunContext& ctx) {
  start_series(info);
  const std::vector<std::string>& files = info.series_files;
  GdcmSeriesProbe probe(files);  // (forked before the volume exists: fewer pages to copy on write)
  Volume<T> v;
  v.geometry = info.geometry;
  reserve_on_huge_pages(v.voxels, static_cast<size_t>(v.geometry.voxel_count()));  // (fewer page faults)
  v.voxels.resize(static_cast<size_t>(v.geometry.voxel_count()));
  std::vector<Vec3> positions_mm(files.size());  // each file's ImagePositionPatient
  decode_files(files, 0, files.size(), v.voxels.data(), v.voxels.size() / files.size(), positions_mm, probe, ctx);
  if (files.size() > 1) check_slice_positions(files, positions_mm, v.geometry);
  ctx.report("reading DICOM series", 1.0);
  return v;
}

// Slab by slab: a slab's files decoded into one buffer, handed out, the buffer reused. A series
// whose files are not one slice each (a multi-frame file) is read whole and handed out.
template <class T>
void read_series_slabs(const ImageInfo& info, int64_t slab_slices, const std::function<void(int64_t, int64_t, const T*)>& visit,
                       const RunContext& ctx) {
  const Geometry& g = info.geometry;
  const std::vector<std::string>& files = info.series_files;
  const int64_t per_slab = std::clamp<int64_t>(slab_slices, 1, g.dims[2]);
  const auto slice = static_cast<size_t>(g.dims[0] * g.dims[1]);
  if (static_cast<int64_t>(files.size()) != g.dims[2]) {
    const Volume<T> v = read_series<T>(info, ctx);
    for (int64_t k0 = 0; k0 < g.dims[2]; k0 += per_slab)
      visit(k0, std::min(per_slab, g.dims[2] - k0), v.voxels.data() + static_cast<size_t>(k0) * slice);
    return;
  }
  start_series(info);
  GdcmSeriesProbe probe(files);  // (forked before the slab exists: fewer pages to copy on write)
  std::vector<T> slab(static_cast<size_t>(per_slab) * slice);
  std::vector<Vec3> positions_mm(files.size());
  for (int64_t k0 = 0; k0 < g.dims[2]; k0 += per_slab) {
    const int64_t slices = std::min(per_slab, g.dims[2] - k0);
    decode_files(files, static_cast<size_t>(k0), static_cast<size_t>(k0 + slices), slab.data(), slice, positions_mm,
                 probe, ctx);
    visit(k0, slices, slab.data());
  }
  if (files.size() > 1) check_slice_positions(files, positions_mm, g);
  ctx.report("reading DICOM series", 1.0);
}

}  // namespace

ScalarVolume read_dicom_voxels(const ImageInfo& info, const RunContext& ctx) { return read_series<float>(info, ctx); }

LabelVolume read_dicom_labels(const ImageInfo& info, const RunContext& ctx) { return read_series<int64_t>(info, ctx); }

void read_dicom_voxel_slabs(const ImageInfo& info, int64_t slab_slices,
                            const std::function<void(int64_t, int64_t, const float*)>& visit, const RunContext& ctx) {
  read_series_slabs<float>(info, slab_slices, visit, ctx);
}

void read_dicom_label_slabs(const ImageInfo& info, int64_t slab_slices,
                            const std::function<void(int64_t, int64_t, const int64_t*)>& visit, const RunContext& ctx) {
  read_series_slabs<int64_t>(info, slab_slices, visit, ctx);
}

}  // namespace skelnav::detail
