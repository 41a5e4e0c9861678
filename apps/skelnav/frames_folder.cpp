#include "frames_folder.hpp"

#include <cctype>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/io/output_stage.hpp"
#include "skelnav/io/png_io.hpp"

namespace skelnav::cli {

namespace fs = std::filesystem;

std::string frame_file_name(size_t i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%05zu.png", i);
  return name;
}

bool is_frame_file_name(const std::string& name) {
  const std::string prefix = "frame_", suffix = ".png";
  if (name.size() < prefix.size() + 5 + suffix.size()) return false;
  if (name.compare(0, prefix.size(), prefix) != 0) return false;
  if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) return false;
  for (size_t c = prefix.size(); c < name.size() - suffix.size(); ++c)
    if (!std::isdigit(static_cast<unsigned char>(name[c]))) return false;
  return true;
}

namespace {

// Rendered frames waiting for an encoder. Bounded, so rendering never runs far ahead of the
// disk (a frame of 512x512 is 1 MB); the first error stops both sides.
class EncodeQueue {
 public:
  explicit EncodeQueue(size_t capacity) : capacity_(capacity) {}

  // Blocks while full; false when an encoder has failed (stop rendering).
  bool push(size_t index, Image image) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return pending_.size() < capacity_ || error_; });
    if (error_) return false;
    pending_.push_back({index, std::move(image)});
    changed_.notify_all();
    return true;
  }
  // No more frames (also after the caller failed): encoders drain what is queued, then end.
  void close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    changed_.notify_all();
  }
  // Blocks for the next frame; false when closed and empty, or after an error.
  bool pop(size_t& index, Image& image) {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return !pending_.empty() || closed_ || error_; });
    if (error_ || pending_.empty()) return false;
    index = pending_.front().first;
    image = std::move(pending_.front().second);
    pending_.pop_front();
    changed_.notify_all();
    return true;
  }
  void fail(std::exception_ptr e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e;
    changed_.notify_all();
  }
  std::exception_ptr error() {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  size_t capacity_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::pair<size_t, Image>> pending_;
  bool closed_ = false;
  std::exception_ptr error_;
};

// Frame files of `folder` whose index is `count` or more: what an earlier, longer run left.
std::vector<fs::path> frames_past(const fs::path& folder, size_t count) {
  std::vector<fs::path> old;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (!is_frame_file_name(name)) continue;
    const std::string digits = name.substr(6, name.size() - 10);  // (between "frame_" and ".png")
    if (digits.size() > 18 || std::stoull(digits) >= count) old.push_back(entry.path());
  }
  return old;
}

}  // namespace

void write_frames_folder(const fs::path& folder, size_t count, const std::function<Image(size_t)>& frame,
                         bool replace_frames, int encoder_threads) {
  std::error_code error;
  const bool created = fs::create_directory(folder, error);
  if (error)
    throw InputError("cannot create the frames folder " + folder.string() + ": " + error.message() +
                     "; check that its parent exists and that you may write there");
  try {
    OutputStage outputs(replace_frames);
    std::vector<fs::path> staged(count);
    for (size_t i = 0; i < count; ++i) staged[i] = outputs.stage(folder / frame_file_name(i));
    const size_t threads = static_cast<size_t>(std::max(1, encoder_threads));
    EncodeQueue queue(2 * threads);
    std::vector<std::thread> encoders;
    for (size_t t = 0; t < threads; ++t)
      encoders.emplace_back([&] {
        size_t i = 0;
        Image image;
        while (queue.pop(i, image)) {
          try {
            write_png_rgba8(staged[i], image.width, image.height, image.rgba, kFrameCompressionLevel);
          } catch (...) {
            queue.fail(std::current_exception());
          }
        }
      });
    std::exception_ptr rendering;
    try {
      for (size_t i = 0; i < count && queue.push(i, frame(i)); ++i) {
      }
    } catch (...) {
      rendering = std::current_exception();
      queue.fail(rendering);  // (encoders stop; what they wrote is discarded with the stage)
    }
    queue.close();
    for (std::thread& t : encoders) t.join();
    if (rendering) std::rethrow_exception(rendering);
    if (const std::exception_ptr e = queue.error()) std::rethrow_exception(e);
    // With --force the old frames go only once all new ones are in place.
    outputs.publish();
    if (replace_frames)
      for (const fs::path& old : frames_past(folder, count)) fs::remove(old, error);
  } catch (...) {
    if (created) fs::remove(folder, error);  // (only when empty: a file another run put there stays)
    throw;
  }
}

}  // namespace skelnav::cli
