// The frames folder of `skelnav flythrough -o FOLDER` (apps/skelnav/frames_folder.hpp), all or
// none (issue 28) and encoded beside the rendering (issue 30): the frames of one whole run
// appear, in order, whatever the encoder count; a failure while rendering or writing leaves
// the folder as it was (or absent); without --force no frame file is replaced, with it none
// of an earlier, longer run is left behind and other files stay.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "frames_folder.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/render/image.hpp"
#include "testing/test_support.hpp"

namespace skelnav::cli {
namespace {

namespace fs = std::filesystem;

// Frame i: 24x16, every pixel (i, x, y) so that each frame and its order can be told apart.
Image numbered_frame(size_t i) {
  Image img;
  img.width = 24;
  img.height = 16;
  img.rgba.resize(4 * 24 * 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 24; ++x) {
      uint8_t* p = &img.rgba[static_cast<size_t>(4 * (x + 24 * y))];
      p[0] = static_cast<uint8_t>(i);
      p[1] = static_cast<uint8_t>(x);
      p[2] = static_cast<uint8_t>(y);
      p[3] = 255;
    }
  return img;
}

std::vector<std::string> names_in(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(FramesFolder, EveryFrameInOrderForAnyEncoderCount) {
  for (const int encoders : {1, 2, 5}) {
    const fs::path folder = testing::scratch_dir() / "frames";
    write_frames_folder(folder, 40, numbered_frame, false, encoders);
    const std::vector<std::string> names = names_in(folder);
    ASSERT_EQ(names.size(), 40u) << encoders << " encoders";
    for (size_t i = 0; i < names.size(); ++i) {
      ASSERT_EQ(names[i], frame_file_name(i));
      const Image read = read_png(folder / names[i]);
      EXPECT_EQ(read.rgba, numbered_frame(i).rgba) << names[i] << ", " << encoders << " encoders";
    }
  }
}

TEST(FramesFolder, AFailureWhileRenderingLeavesNothing) {
  const fs::path dir = testing::scratch_dir();
  auto failing = [](size_t i) {
    if (i == 7) throw InputError("frame 7 failed");
    return numbered_frame(i);
  };
  // A folder the run would create: absent afterwards.
  EXPECT_THROW(write_frames_folder(dir / "new", 20, failing, false, 2), InputError);
  EXPECT_FALSE(fs::exists(dir / "new"));
  // An existing folder: exactly as it was, with --force too (nothing staged is left).
  fs::create_directories(dir / "old");
  std::ofstream(dir / "old" / "frame_00000.png") << "earlier";
  std::ofstream(dir / "old" / "notes.txt") << "mine";
  EXPECT_THROW(write_frames_folder(dir / "old", 20, failing, true, 2), InputError);
  EXPECT_EQ(names_in(dir / "old"), (std::vector<std::string>{"frame_00000.png", "notes.txt"}));
  EXPECT_EQ(testing::read_text(dir / "old" / "frame_00000.png"), "earlier");
}

TEST(FramesFolder, AFailureWhileEncodingLeavesNothing) {
  const fs::path dir = testing::scratch_dir();
  auto bad_size = [](size_t i) {
    Image img = numbered_frame(i);
    if (i == 5) img.rgba.resize(3);  // the PNG writer refuses a buffer of the wrong size
    return img;
  };
  EXPECT_THROW(write_frames_folder(dir / "new", 30, bad_size, false, 2), InputError);
  EXPECT_FALSE(fs::exists(dir / "new"));
}

TEST(FramesFolder, WithoutForceAFrameThatAppearedIsNeverReplaced) {
  // The command refuses a folder holding frames before it starts; a frame another run wrote
  // meanwhile is found at publication: nothing of this run is published.
  const fs::path folder = testing::scratch_dir() / "frames";
  auto racing = [&](size_t i) {
    if (i == 3) std::ofstream(folder / frame_file_name(8)) << "the other run's";
    return numbered_frame(i);
  };
  try {
    write_frames_folder(folder, 12, racing, false, 2);
    FAIL() << "a frame that appeared meanwhile was replaced";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(frame_file_name(8)), std::string::npos) << e.what();
  }
  EXPECT_EQ(names_in(folder), (std::vector<std::string>{frame_file_name(8)}));
  EXPECT_EQ(testing::read_text(folder / frame_file_name(8)), "the other run's");
}

TEST(FramesFolder, WithForceNoFrameOfALongerEarlierRunIsLeft) {
  const fs::path folder = testing::scratch_dir() / "frames";
  write_frames_folder(folder, 30, numbered_frame, false, 2);
  std::ofstream(folder / "notes.txt") << "mine";
  std::ofstream(folder / "frame_0000000000000000000123.png") << "odd but a frame name";
  write_frames_folder(folder, 10, numbered_frame, true, 2);
  std::vector<std::string> expected;
  for (size_t i = 0; i < 10; ++i) expected.push_back(frame_file_name(i));
  expected.push_back("notes.txt");
  EXPECT_EQ(names_in(folder), expected);
  EXPECT_EQ(read_png(folder / frame_file_name(9)).rgba, numbered_frame(9).rgba);
}

}  // namespace
}  // namespace skelnav::cli
