// Google Benchmark micro-benchmarks of the DFB (distance_from_boundary_mm) on the
// synthetic tortuous tube in the paper's 512x512x361 scan at 0.7x0.7x1.0 mm:
// region sizes 0.3M and 3M voxels, 1 and 2 threads. The region is built once per
// size (outside the timed loop); only the three EDT passes are timed.
//   skelnav-micro-bench --benchmark_filter=Dfb

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "../synthetic_tube.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"

namespace {

// Regions by target size, built on first use (a benchmark binary's fixture cache).
const skelnav::Region& tube_region(int64_t target_voxels) {
  static std::map<int64_t, std::unique_ptr<skelnav::Region>> cache;
  auto& slot = cache[target_voxels];
  if (!slot) {
    skelnav::bench::TubeOptions o;
    o.target_voxels = target_voxels;
    slot = std::make_unique<skelnav::Region>(skelnav::Region::from_mask(skelnav::bench::make_tube_mask(o)));
  }
  return *slot;
}

void BM_DfbTube(benchmark::State& state) {
  const skelnav::Region& region = tube_region(state.range(0));
  skelnav::RunContext ctx;
  ctx.threads = static_cast<int>(state.range(1));
  for (auto _ : state) {
    std::vector<float> dfb = skelnav::distance_from_boundary_mm(region, ctx);
    benchmark::DoNotOptimize(dfb.data());
  }
  state.counters["region_voxels"] = static_cast<double>(region.size());
  state.counters["s_per_voxel"] = benchmark::Counter(static_cast<double>(region.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}
BENCHMARK(BM_DfbTube)
    ->ArgNames({"voxels", "threads"})
    ->Args({300'000, 1})
    ->Args({300'000, 2})
    ->Args({3'000'000, 1})
    ->Args({3'000'000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
