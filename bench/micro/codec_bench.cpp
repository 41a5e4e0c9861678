// Google Benchmark comparisons of the gzip codecs skelnav could use, on the data it writes and
// reads: zlib (what it used) and ISA-L's igzip (what io/slab_payload.cpp and io/voxel_stream.cpp
// now use), one core.
//   Deflate/<codec>/<data>: the paper-scale colon phantom's int16 CT and its DFB field (float32,
//     0 outside the lumen) cut into the slab writer's slabs, each raw-deflated to a sync flush
//     as the writer does; counters: the compressed size (MB) and the input's MB/s.
//   Inflate/<codec>/<data>: one gzip member as other tools write it (zlib level 6, as nibabel
//     does), streamed into 1 MB of output at a time as the reader does: the phantom's lumen mask
//     (uint8, mostly 0) and its int16 CT; and ../shared/data's brain_vessels_1.nii.gz when present.
//   skelnav-micro-bench --benchmark_filter='Deflate|Inflate'

#include <benchmark/benchmark.h>

#include <isa-l/igzip_lib.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/scan_slabs.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace {

using Bytes = std::vector<unsigned char>;

struct ColonData {
  Bytes ct_int16, dfb_float32, lumen_uint8;
  size_t ct_slab = 0, dfb_slab = 0;  // the slab writer's slab sizes (bytes)
};

const ColonData& colon() {
  static const ColonData data = [] {
    ColonData d;
    const skelnav::Phantom p = skelnav::make_colon_phantom();
    const size_t n = p.ct.voxels.size();
    std::vector<int16_t> ct(n);
    for (size_t v = 0; v < n; ++v) ct[v] = static_cast<int16_t>(std::lround(p.ct.voxels[v]));
    const auto* ct_bytes = reinterpret_cast<const unsigned char*>(ct.data());
    d.ct_int16.assign(ct_bytes, ct_bytes + n * sizeof(int16_t));
    const skelnav::Region region = skelnav::Region::from_mask(p.lumen);
    const std::vector<float> dfb = skelnav::distance_from_boundary_mm(region);
    std::vector<float> field(n, 0.0f);
    for (int64_t r = 0; r < region.size(); ++r)
      field[static_cast<size_t>(p.ct.geometry.linear_index(region.scan_ijk_of(r)))] = dfb[static_cast<size_t>(r)];
    const auto* field_bytes = reinterpret_cast<const unsigned char*>(field.data());
    d.dfb_float32.assign(field_bytes, field_bytes + n * sizeof(float));
    d.lumen_uint8.assign(p.lumen.voxels.begin(), p.lumen.voxels.end());
    const auto slice = static_cast<size_t>(p.ct.geometry.dims[0] * p.ct.geometry.dims[1]);
    const auto slices = static_cast<size_t>(skelnav::default_slab_slices(p.ct.geometry));
    d.ct_slab = slices * slice * sizeof(int16_t);
    d.dfb_slab = slices * slice * sizeof(float);
    return d;
  }();
  return data;
}

// One slab raw-deflated to a sync flush; returns the compressed size.
size_t zlib_piece(std::span<const unsigned char> in, int level, Bytes& out) {
  z_stream z{};
  deflateInit2(&z, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY);
  out.resize(deflateBound(&z, static_cast<uLong>(in.size())) + 16);
  z.next_in = const_cast<unsigned char*>(in.data());
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_SYNC_FLUSH);
  const size_t used = out.size() - z.avail_out;
  deflateEnd(&z);
  return used;
}

size_t igzip_piece(std::span<const unsigned char> in, int level, Bytes& out, Bytes& level_buf) {
  level_buf.resize(ISAL_DEF_LVL3_DEFAULT);  // (the largest level's tables serve every level)
  out.resize(in.size() + in.size() / 64 + 4096);
  isal_zstream z;
  isal_deflate_init(&z);
  z.level = static_cast<uint32_t>(level);
  z.level_buf = level > 0 ? level_buf.data() : nullptr;
  z.level_buf_size = level > 0 ? static_cast<uint32_t>(level_buf.size()) : 0;
  z.flush = SYNC_FLUSH;
  z.next_in = const_cast<unsigned char*>(in.data());
  z.avail_in = static_cast<uint32_t>(in.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uint32_t>(out.size());
  isal_deflate(&z);
  return out.size() - z.avail_out;
}

// args: codec (0 zlib, 1 igzip), level, data (0 CT, 1 DFB)
void BM_Deflate(benchmark::State& state) {
  const ColonData& d = colon();
  const bool igzip = state.range(0) == 1;
  const int level = static_cast<int>(state.range(1));
  const Bytes& data = state.range(2) == 0 ? d.ct_int16 : d.dfb_float32;
  const size_t slab = state.range(2) == 0 ? d.ct_slab : d.dfb_slab;
  Bytes out, level_buf;
  size_t packed = 0;
  for (auto _ : state) {
    packed = 0;
    for (size_t at = 0; at < data.size(); at += slab) {
      const std::span<const unsigned char> piece(data.data() + at, std::min(slab, data.size() - at));
      packed += igzip ? igzip_piece(piece, level, out, level_buf) : zlib_piece(piece, level, out);
    }
  }
  state.SetLabel(std::string(igzip ? "igzip" : "zlib") + " level " + std::to_string(level) + ", " +
                 (state.range(2) == 0 ? "int16 CT" : "float32 DFB"));
  state.counters["packed_MB"] = static_cast<double>(packed) / 1e6;
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_Deflate)
    ->Args({0, 1, 0})->Args({1, 1, 0})->Args({1, 2, 0})->Args({1, 3, 0})
    ->Args({0, 1, 1})->Args({1, 1, 1})->Args({1, 2, 1})->Args({1, 3, 1})
    ->Unit(benchmark::kMillisecond)->Iterations(3);

Bytes gzip_member(const Bytes& raw) {
  z_stream z{};
  deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
  Bytes out(deflateBound(&z, static_cast<uLong>(raw.size())) + 64);
  z.next_in = const_cast<unsigned char*>(raw.data());
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = out.data();
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(out.size() - z.avail_out);
  deflateEnd(&z);
  return out;
}

const Bytes* inflate_input(int which) {
  static const Bytes lumen = gzip_member(colon().lumen_uint8), ct = gzip_member(colon().ct_int16);
  static const Bytes brain = [] {
    const std::filesystem::path p = std::filesystem::path(__FILE__).parent_path() /
                                    "../../../shared/data/med-rad-trees/brain_vessels_1.nii.gz";
    std::ifstream f(p, std::ios::binary);
    return Bytes(std::istreambuf_iterator<char>(f), {});
  }();
  const Bytes* b = which == 0 ? &lumen : which == 1 ? &ct : &brain;
  return b->empty() ? nullptr : b;
}

// Inflates the member 1 MB of output at a time; returns the bytes out.
size_t zlib_inflate(const Bytes& in, Bytes& out) {
  z_stream z{};
  inflateInit2(&z, 15 + 32);
  z.next_in = const_cast<unsigned char*>(in.data());
  z.avail_in = static_cast<uInt>(in.size());
  size_t total = 0;
  int r = Z_OK;
  while (r == Z_OK) {
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    r = inflate(&z, Z_NO_FLUSH);
    total += out.size() - z.avail_out;
  }
  inflateEnd(&z);
  return total;
}

size_t igzip_inflate(const Bytes& in, Bytes& out) {
  const auto s = std::make_unique<inflate_state>();
  isal_inflate_init(s.get());
  s->crc_flag = ISAL_GZIP;
  s->next_in = const_cast<unsigned char*>(in.data());
  s->avail_in = static_cast<uint32_t>(in.size());
  size_t total = 0;
  while (s->block_state != ISAL_BLOCK_FINISH) {
    s->next_out = out.data();
    s->avail_out = static_cast<uint32_t>(out.size());
    if (isal_inflate(s.get()) < 0) break;
    total += out.size() - s->avail_out;
  }
  return total;
}

// args: codec (0 zlib, 1 igzip), data (0 lumen mask, 1 CT, 2 brain_vessels_1.nii.gz)
void BM_Inflate(benchmark::State& state) {
  const Bytes* in = inflate_input(static_cast<int>(state.range(1)));
  if (!in) {
    state.SkipWithError("../shared/data/med-rad-trees/brain_vessels_1.nii.gz is absent");
    return;
  }
  const bool igzip = state.range(0) == 1;
  Bytes out(size_t{1} << 20);
  size_t total = 0;
  for (auto _ : state) total = igzip ? igzip_inflate(*in, out) : zlib_inflate(*in, out);
  const char* data[] = {"uint8 lumen mask", "int16 CT", "brain_vessels_1.nii.gz"};
  state.SetLabel(std::string(igzip ? "igzip" : "zlib") + ", " + data[state.range(1)]);
  state.counters["inflated_MB"] = static_cast<double>(total) / 1e6;
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * total));
}
BENCHMARK(BM_Inflate)
    ->Args({0, 0})->Args({1, 0})->Args({0, 1})->Args({1, 1})->Args({0, 2})->Args({1, 2})
    ->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
