// OutputStage: a command's outputs all or none, and never over a file that appeared
// meanwhile (issue 28).

#include "skelnav/io/output_stage.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

void put(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Only the files a user would see: no staging folder is left behind.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(OutputStage, PublishesEveryOutputTogether) {
  const fs::path dir = testing::scratch_dir();
  OutputStage stage(false);
  const fs::path a = stage.stage(dir / "a.json"), b = stage.stage(dir / "b.csv");
  put(a, "A");
  put(b, "B");
  EXPECT_TRUE(names_in(dir).size() == 1 && names_in(dir)[0].rfind(".skelnav-stage-", 0) == 0);
  stage.publish();
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"a.json", "b.csv"}));
  EXPECT_EQ(testing::read_text(dir / "a.json"), "A");
}

TEST(OutputStage, AFailureBeforePublishingLeavesNothing) {
  const fs::path dir = testing::scratch_dir();
  try {
    OutputStage stage(false);
    put(stage.stage(dir / "first.json"), "1");
    throw InputError("a late failure");  // e.g. the second output's writer
  } catch (const InputError&) {
  }
  EXPECT_TRUE(names_in(dir).empty());
}

TEST(OutputStage, NeverReplacesAFileThatAppearedMeanwhileAndTakesBackTheRest) {
  const fs::path dir = testing::scratch_dir();
  OutputStage stage(false);
  put(stage.stage(dir / "a.json"), "mine");
  put(stage.stage(dir / "b.json"), "mine");
  put(dir / "b.json", "theirs");  // another run wrote it after our checks
  try {
    stage.publish();
    ADD_FAILURE() << "published over an existing file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("b.json exists"), std::string::npos) << e.what();
  }
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"b.json"}));  // a.json taken back
  EXPECT_EQ(testing::read_text(dir / "b.json"), "theirs");
}

TEST(OutputStage, TwoRunsRacingForOneNameLeaveTheFirstIntact) {
  const fs::path dir = testing::scratch_dir();
  OutputStage first(false), second(false);
  put(first.stage(dir / "out.json"), "first");
  put(second.stage(dir / "out.json"), "second");
  first.publish();
  EXPECT_THROW(second.publish(), InputError);
  EXPECT_EQ(testing::read_text(dir / "out.json"), "first");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{"out.json"}));
}

TEST(OutputStage, ForceReplaces) {
  const fs::path dir = testing::scratch_dir();
  put(dir / "out.json", "old");
  OutputStage stage(true);
  put(stage.stage(dir / "out.json"), "new");
  stage.publish();
  EXPECT_EQ(testing::read_text(dir / "out.json"), "new");
}

TEST(OutputStage, ADetachedHeadersDataFileObeysTheSameRules) {
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {4, 3, 2};
  const MaskVolume mask(g, 1);
  {
    OutputStage stage(false);
    write_volume(mask, stage.stage(dir / "m.nhdr"));
    stage.publish();
  }
  const std::vector<std::string> written = names_in(dir);
  ASSERT_EQ(written.size(), 2u) << "the header and its data file";
  EXPECT_EQ(read_scan(dir / "m.nhdr").voxels.size(), 24u);
  // The header gone but its data file still there (the user's): a new header must not
  // replace that data file.
  fs::remove(dir / "m.nhdr");
  const std::string data_name = written[0] == "m.nhdr" ? written[1] : written[0];
  put(dir / data_name, "the user's file");
  OutputStage stage(false);
  write_volume(mask, stage.stage(dir / "m.nhdr"));
  EXPECT_THROW(stage.publish(), InputError);
  EXPECT_EQ(testing::read_text(dir / data_name), "the user's file");
  EXPECT_EQ(names_in(dir), (std::vector<std::string>{data_name}));
}

TEST(OutputStage, AFolderThatCannotBeWrittenIsAnInputError) {
  OutputStage stage(false);
  EXPECT_THROW(stage.stage(testing::scratch_dir() / "no-such-folder" / "x.json"), InputError);
}

}  // namespace
}  // namespace skelnav
