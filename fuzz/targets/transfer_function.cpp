// Fuzz target: *.tf.json through read_transfer_function_json.
#include "fuzz_target.hpp"
#include "skelnav/render/transfer_function_json.hpp"

namespace skelnav::fuzz {

int transfer_function(const uint8_t* data, size_t size) {
  const auto file = write_file(fresh_scratch_dir(), "input.tf.json", {reinterpret_cast<const char*>(data), size});
  return guarded([&] { read_transfer_function_json(file); });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(transfer_function)
