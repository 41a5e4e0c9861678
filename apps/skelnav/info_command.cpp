// skelnav info PATH: what a scan is (format, dims, spacing, origin, direction, pixel
// type, value range) and, for a DICOM folder, the series found in it. Reads headers
// only, then the voxels once for the value range (skip that with --header-only).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "cli_common.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/io/image_info.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/scan_slabs.hpp"
#include "subcommands.hpp"

namespace skelnav::cli {
namespace {

struct InfoOptions {
  std::string path;
  std::string series_uid;
  int64_t volume = -1;
  int threads = 0;
  bool header_only = false;
};

std::string g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v == 0 ? 0.0 : v);  // no "-0"
  return buf;
}

void run_info(const InfoOptions& o) {
  const ReadOptions read{.series_uid = o.series_uid, .volume = o.volume};
  const ImageInfo info = read_image_info(o.path, read);
  const Geometry& geo = info.geometry;
  std::printf("path:        %s\n", info.path.string().c_str());
  std::printf("format:      %s\n", info.format.c_str());
  std::printf("dimension:   %d\n", info.dimension);
  std::string sizes;  // every axis stored (a 4-D file's volumes too)
  int64_t all_voxels = 1;
  for (size_t a = 0; a < info.sizes.size(); ++a) {
    sizes += (a ? " x " : "") + std::to_string(info.sizes[a]);
    all_voxels *= info.sizes[a];
  }
  if (info.sizes.size() > 3)
    std::printf("dims:        %s (%lld voxels; volumes of %lld)\n", sizes.c_str(), static_cast<long long>(all_voxels),
                static_cast<long long>(geo.voxel_count()));
  else
    std::printf("dims:        %lld x %lld x %lld (%lld voxels)\n", static_cast<long long>(geo.dims[0]),
                static_cast<long long>(geo.dims[1]), static_cast<long long>(geo.dims[2]),
                static_cast<long long>(geo.voxel_count()));
  std::printf("spacing_mm:  %s %s %s\n", g(geo.spacing_mm.x).c_str(), g(geo.spacing_mm.y).c_str(),
              g(geo.spacing_mm.z).c_str());
  std::printf("origin_mm:   %s %s %s (LPS)\n", g(geo.origin_mm.x).c_str(), g(geo.origin_mm.y).c_str(),
              g(geo.origin_mm.z).c_str());
  const auto& d = geo.direction;
  std::printf("direction:   [%s %s %s; %s %s %s; %s %s %s] (columns: index axes i, j, k in LPS)\n", g(d[0]).c_str(),
              g(d[1]).c_str(), g(d[2]).c_str(), g(d[3]).c_str(), g(d[4]).c_str(), g(d[5]).c_str(), g(d[6]).c_str(),
              g(d[7]).c_str(), g(d[8]).c_str());
  std::printf("extent_mm:   %s x %s x %s\n", g(geo.spacing_mm.x * static_cast<double>(geo.dims[0])).c_str(),
              g(geo.spacing_mm.y * static_cast<double>(geo.dims[1])).c_str(),
              g(geo.spacing_mm.z * static_cast<double>(geo.dims[2])).c_str());
  std::printf("pixel type:  %s, %s\n", info.component_type.c_str(),
              info.components == 1 ? "scalar" : (std::to_string(info.components) + " components").c_str());
  for (const std::string& note : info.notes) std::printf("%s\n", note.c_str());
  if (!info.series.empty()) {
    std::printf("series:      %zu found (* = read by default or by --series)\n", info.series.size());
    for (const DicomSeriesInfo& s : info.series) {
      std::printf("  %s %s  %lld slices", s.gdcm_id == info.selected_uid ? "*" : " ", s.uid.c_str(),
                  static_cast<long long>(s.slices));
      if (!s.modality.empty()) std::printf("  %s", s.modality.c_str());
      if (!s.description.empty()) std::printf("  \"%s\"", s.description.c_str());
      if (s.gdcm_id != s.uid) std::printf("  (GDCM id %s)", s.gdcm_id.c_str());
      std::printf("\n");
    }
  }
  if (o.header_only) return;
  std::fflush(stdout);
  const bool usable = info.components == 1 && info.dimension >= 3 && geo.dims[0] > 1 && geo.dims[1] > 1 &&
                      geo.dims[2] > 1;
  if (!usable) {
    std::printf("value range: not computed (%s; skelnav needs a scalar 3-D volume)\n",
                info.components != 1 ? "vector image" : "not a 3-D volume");
    return;
  }
  RunContext ctx;
  ctx.threads = o.threads;
  // Slab by slab, so memory is a slab's, not the scan's; slabs of about 16M voxels, so that a
  // DICOM series' threads wait for one another (at each slab's end) only every 16M voxels.
  SlabReadOptions slabs;
  slabs.slab_slices = std::max<int64_t>(1, (int64_t{16} << 20) / std::max<int64_t>(1, geo.dims[0] * geo.dims[1]));
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  int64_t nan = 0;
  read_scan_slabs(info, read, slabs, [&](int64_t, int64_t slices, const float* values) {
    const int64_t n = slices * geo.dims[0] * geo.dims[1];
    for (int64_t i = 0; i < n; ++i) {
      const float v = values[i];
      if (std::isnan(v)) {
        ++nan;
        continue;
      }
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }, ctx);
  if (lo > hi) {
    std::printf("value range: none (every voxel is NaN)\n");
  } else {
    std::printf("value range: %s .. %s%s%s%s\n", g(lo).c_str(), g(hi).c_str(), info.sizes.size() > 3 ? " (the volume read)" : "",
                info.values.empty() ? "" : "; values: ", info.values.c_str());
  }
  if (nan > 0) std::printf("NaN voxels:  %lld\n", static_cast<long long>(nan));
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand("info", "Describe a scan: geometry, pixel type, value range, DICOM series");
  sub->add_option("path", options->path, "A DICOM folder (or file), .nii/.nii.gz, .nrrd/.nhdr or .mha/.mhd")
      ->required();
  sub->add_option("--series", options->series_uid, "DICOM: the SeriesInstanceUID to describe (default: most slices)");
  sub->add_option("--volume", options->volume, "4-D file: the volume whose value range to show, from 0 (default: the first)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--header-only", options->header_only, "Do not read the voxels (no value range)");
  sub->add_option("--threads", options->threads, "Threads decoding a DICOM series' files (0: all cores)")
      ->check(CLI::NonNegativeNumber);
  sub->callback([options] { run_info(*options); });
}

}  // namespace skelnav::cli
