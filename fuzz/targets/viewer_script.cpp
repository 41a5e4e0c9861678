// Fuzz target: a viewer script's text (skelnav-view --script) through parse_input_script, then
// the events of its first frames and of its last, as the headless replay asks for them.
#include "fuzz_target.hpp"
#include "viewer/script.hpp"

namespace skelnav::fuzz {

int viewer_script(const uint8_t* data, size_t size) {
  return guarded([&] {
    const viewer::InputScript script = viewer::parse_input_script({reinterpret_cast<const char*>(data), size});
    for (int frame = 0; frame < 3; ++frame) viewer::events_of_frame(script, frame);
    if (!script.events.empty()) viewer::events_of_frame(script, script.events.back().frame);
  });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(viewer_script)
