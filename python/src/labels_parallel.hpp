#pragma once
// skeletonize_labels' engine: every label of a label volume found in one pass
// (segment/label_regions.hpp), then the labels skeletonized in parallel, one label per worker
// thread at a time (largest first, so the long ones do not come last), each label's work serial
// inside (ctx.threads 1: the same result as any thread count). No Python in here: the caller
// polls for Ctrl-C through `poll` while the workers run.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <vector>

#include "skeleton_call.hpp"
#include "skelnav/segment/label_regions.hpp"

namespace skelnav::python {

struct LabelsCall {
  int connectivity = 26;
  bool all_components = false;   // false: each label's largest component (skeletonize of it alone)
  int64_t min_voxels = 1000;      // labels (and, with all_components, components) smaller are skipped
  std::optional<std::vector<int64_t>> labels;  // only these labels; none: every nonzero label
  int threads = 0;                // 0: all cores
  bool keep_regions = false;      // keep each label's Region and DFB (for previews): 12+ bytes per voxel
};

struct LabelSkeletons {
  /// label -> its skeletons: one (the largest component) or, with all_components, one per
  /// component of at least min_voxels voxels, largest first.
  std::map<int64_t, std::vector<SkeletonResult>> skeletons;
  std::map<int64_t, int64_t> skipped_voxels;  // label -> voxels of components left out (smaller ones)
};

/// `poll` is called about every 50 ms on the calling thread while the workers run; returning
/// false cancels (Cancelled is thrown once the workers stop). An InputError of a label is
/// rethrown, prefixed "label N: ", after every worker stopped (the first label's in label order).
LabelSkeletons skeletonize_labels(const LabelVolumeView& volume, const LabelsCall& labels, const SkeletonCall& call,
                                  const std::function<bool()>& poll);

}  // namespace skelnav::python
