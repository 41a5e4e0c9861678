#include "labels_parallel.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "skelnav/core/error.hpp"
#include "skelnav/core/freed_memory_reuse.hpp"

namespace skelnav::python {

LabelSkeletons skeletonize_labels(const LabelVolumeView& volume, const LabelsCall& lc, const SkeletonCall& call,
                                  const std::function<bool()>& poll) {
  if (lc.connectivity != 6 && lc.connectivity != 26)
    throw InputError("connectivity=" + std::to_string(lc.connectivity) + " is not valid: give 6 or 26");
  if (lc.min_voxels < 1) throw InputError("min_voxels=" + std::to_string(lc.min_voxels) + " is not valid: give 1 or more");
  // (Region after region, each label's arrays are built and freed: reused, they are not
  // faulted in again.)
  keep_freed_memory_for_reuse();
  // Every label's runs in the one pass: a label's region is then built from its own voxels,
  // not by reading its box again (tubes across a volume have boxes 30x their voxels).
  RunContext pass;
  pass.threads = lc.threads;
  std::vector<LabelVoxels> found = label_voxels(volume, pass);
  if (lc.labels) {
    std::vector<LabelVoxels> chosen;
    for (const int64_t l : *lc.labels) {
      const auto it = std::find_if(found.begin(), found.end(), [l](const LabelVoxels& e) { return e.extent.label == l; });
      if (it == found.end())
        throw InputError("labels= names label " + std::to_string(l) + ", which the volume does not hold");
      chosen.push_back(*it);
    }
    found = std::move(chosen);
  }
  LabelSkeletons out;
  std::erase_if(found, [&](const LabelVoxels& e) {
    if (e.extent.voxels >= lc.min_voxels) return false;
    out.skipped_voxels[e.extent.label] = e.extent.voxels;
    return true;
  });
  // Largest first: the workers end at about the same time.
  std::stable_sort(found.begin(), found.end(),
                   [](const auto& a, const auto& b) { return a.extent.voxels > b.extent.voxels; });
  std::vector<LabelExtent> extents;
  for (const LabelVoxels& e : found) extents.push_back(e.extent);

  const size_t n = extents.size();
  std::vector<std::vector<SkeletonResult>> results(n);
  std::vector<int64_t> skipped(n, 0);
  std::vector<std::exception_ptr> errors(n);
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  RunContext serial;
  serial.threads = 1;
  serial.progress = [&stop](std::string_view, double) { return !stop.load(); };

  const auto work = [&] {
    for (size_t t = next++; t < n && !stop.load(); t = next++) {
      const LabelExtent& e = extents[t];
      try {
        MaskOptions mo;
        mo.label = e.label;
        mo.choice = {lc.connectivity, lc.all_components, lc.all_components ? lc.min_voxels : 1};
        mo.name = "the label volume";
        Segmentation s;
        try {
          s = label_region(volume, found[t], mo);
          std::vector<LabelRun>().swap(found[t].runs);  // (not needed again)
        } catch (const InputError&) {
          if (!lc.all_components) throw;
          continue;  // no component of min_voxels: the label is skipped (skipped_voxels)
        }
        int64_t kept = 0;
        for (Region& r : s.regions) {
          kept += r.size();
          SkeletonResult result = skeletonize_region(std::move(r), call, serial);
          result.skeleton.options["label"] = std::to_string(e.label);
          if (!lc.keep_regions) {  // (a volume of many large labels would keep them all)
            result.region.reset();
            result.dfb_mm.reset();
          }
          results[t].push_back(std::move(result));
        }
        skipped[t] = e.voxels - kept;
      } catch (const Cancelled&) {
        stop.store(true);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    }
  };
  const int threads = std::max(1, std::min<int>(RunContext{lc.threads}.thread_count(), static_cast<int>(n)));
  std::vector<std::thread> pool;
  std::mutex m;
  std::condition_variable cv;
  std::atomic<int> running{threads};
  for (int w = 0; w < threads; ++w)
    pool.emplace_back([&] {
      work();
      std::lock_guard lock(m);
      --running;
      cv.notify_all();
    });
  {
    std::unique_lock lock(m);
    while (running.load() > 0) {
      cv.wait_for(lock, std::chrono::milliseconds(50));
      if (running.load() == 0) break;
      lock.unlock();
      if (poll && !poll()) stop.store(true);
      lock.lock();
    }
  }
  for (std::thread& t : pool) t.join();
  if (stop.load()) throw Cancelled();

  // Errors in label order (not in the order the workers met them).
  std::vector<size_t> order(n);
  for (size_t t = 0; t < n; ++t) order[t] = t;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return extents[a].label < extents[b].label; });
  for (const size_t t : order) {
    if (!errors[t]) continue;
    try {
      std::rethrow_exception(errors[t]);
    } catch (const InputError& error) {
      throw InputError("label " + std::to_string(extents[t].label) + ": " + error.what());
    }
  }
  for (size_t t = 0; t < n; ++t) {
    if (results[t].empty()) {
      out.skipped_voxels[extents[t].label] = extents[t].voxels;
      continue;
    }
    out.skeletons[extents[t].label] = std::move(results[t]);
    if (skipped[t] > 0) out.skipped_voxels[extents[t].label] = skipped[t];
  }
  return out;
}

}  // namespace skelnav::python
