// GDCM run on a file in a child process first: a file it aborts on is refused in our words.

#include "skelnav/io/gdcm_probe.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace
}  // namespace skelnav
