// A differential fuzz target for the DICOM walk (issue 28; docs/fuzzing.md): every file the
// walk (io/dicom_length_check) lets through is read by GDCM's Reader, as our readers do before
// anything else. Run with a small -malloc_limit_mb (4) and -max_len (65536): an allocation past
// it is a length GDCM trusted that the walk did not check; an abort is an assertion the walk
// does not guard. Far faster than the `dicom` target (no ITK, no pixel decoding), so it reaches
// GDCM's second and third readings of a data set that `dicom` rarely does.
// Not in SKELNAV_FUZZ_TARGETS (not run by scripts/fuzz.sh or CI): built by fuzz-all.
#include <gdcmReader.h>
#include <gdcmTrace.h>

#include <cstddef>
#include <cstdint>

#include "fuzz_target.hpp"
#include "skelnav/io/dicom_length_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = [] {
    gdcm::Trace::SetWarning(false);  // (GDCM's warnings on every broken file)
    gdcm::Trace::SetDebug(false);
    gdcm::Trace::SetError(false);
    return true;
  }();
  (void)quiet;
  const auto file = skelnav::fuzz::write_file(skelnav::fuzz::fresh_scratch_dir(), "slice.dcm",
                                              {reinterpret_cast<const char*>(data), size});
  try {
    skelnav::require_dicom_lengths_within_file(file);
  } catch (const skelnav::InputError&) {
    return 0;
  }
  gdcm::Reader reader;
  reader.SetFileName(file.c_str());
  reader.Read();  // (false for many: GDCM gives up cleanly)
  return 0;
}
