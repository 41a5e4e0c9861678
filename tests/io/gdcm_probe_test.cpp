// GDCM run on a file in a child process first: a file it aborts on is refused in our words.

#include "skelnav/io/gdcm_probe.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// A fuzzed bare data set on which GDCM's item repair asserts (iteml == 12) and which the length
// walk passes.
const fs::path kAborts = fs::path(SKELNAV_FUZZ_REGRESSIONS_DIR) / "dicom" / "bare-data-set-item-repair-asserts-in-gdcm.dcm";

TEST(GdcmProbe, FileGdcmAbortsOnIsRefused) {
  ASSERT_TRUE(fs::exists(kAborts));
  try {
    detail::require_gdcm_survives(kAborts);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the DICOM library (GDCM) aborts on it"), std::string::npos) << e.what();
  }
  // The command: exit status 2, our message, none of GDCM's text.
  const auto r = testing::run_cli("info " + testing::shell_quoted(kAborts));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("aborts on it"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("Assertion"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(".txx"), std::string::npos) << r.output;
}

TEST(GdcmProbe, ReadableAndUnreadableFilesPass) {
  // A file GDCM reads, and one it merely fails on (not DICOM): neither aborts.
  const fs::path dir = testing::scratch_dir();
  std::ofstream(dir / "notes.txt") << "not DICOM\n";
  EXPECT_NO_THROW(detail::require_gdcm_survives(dir / "notes.txt"));
  constexpr const char* kChest = "lidc-idri-0314-chest-ct/dicom";
  SKELNAV_REQUIRE_SHARED_DATA(kChest);
  EXPECT_NO_THROW(detail::require_gdcm_survives(testing::shared_data(kChest) / "000001.dcm"));
}

TEST(GdcmProbe, SeriesProbeConfirmsEachSliceAndNamesTheOneGdcmAbortsOn) {
  const fs::path dir = testing::scratch_dir();
  std::ofstream(dir / "a.txt") << "not DICOM\n";
  std::ofstream(dir / "b.txt") << "not DICOM either\n";
  const std::vector<std::string> files{(dir / "a.txt").string(), (dir / "b.txt").string(), kAborts.string(),
                                       (dir / "a.txt").string()};
  detail::GdcmSeriesProbe probe(files);
  EXPECT_NO_THROW(probe.require_survived(1));
  EXPECT_NO_THROW(probe.require_survived(0));
  for (size_t f : {2, 3}) {
    try {
      probe.require_survived(f);
      FAIL() << "no error for file " << f;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(kAborts.filename().string() + ": the DICOM library (GDCM) aborts on it"),
                std::string::npos)
          << e.what();
    }
  }
  // A probe of files that all read (or fail cleanly) confirms every one; one left unasked ends with it.
  detail::GdcmSeriesProbe clean({files[0], files[1]});
  EXPECT_NO_THROW(clean.require_survived(1));
  detail::GdcmSeriesProbe unasked({files[0], files[1]});
}

}  // namespace
}  // namespace skelnav
