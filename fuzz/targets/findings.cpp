// Fuzz target: a findings file (skelnav-view --findings) through read_findings_json, and the
// findings written back as JSON, as the viewer saves them again at exit.
#include "fuzz_target.hpp"
#include "viewer/findings.hpp"

namespace skelnav::fuzz {

int findings(const uint8_t* data, size_t size) {
  const auto file = write_file(fresh_scratch_dir(), "findings.json", {reinterpret_cast<const char*>(data), size});
  return guarded([&] {
    const viewer::Findings read = viewer::read_findings_json(file);
    viewer::findings_json(read);
    viewer::next_finding_name(read);
  });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(findings)
