// parse_json_document / read_json_file / json_integer: our JSON readers' common guard (issue 28).

#include "skelnav/core/json_document.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>
#include <future>

#include "skelnav/core/error.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

std::string nested(int levels) { return std::string(levels, '[') + std::string(levels, ']'); }

std::string message_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(JsonDocument, ParsesOurDocumentsAndRefusesWhatIsNotJson) {
  EXPECT_EQ(parse_json_document(R"({"a": [1, 2.5, "x"]})", "test")["a"][1], 2.5);
  EXPECT_NE(message_of([] { parse_json_document("{\"a\": ", "camera script", "see docs/camera.md"); })
                .find("camera script is not valid JSON"),
            std::string::npos);
  EXPECT_NE(message_of([] { parse_json_document("{} {}", "x"); }).find("not valid JSON"), std::string::npos);
  // The hint says what to do, after the reason.
  EXPECT_NE(message_of([] { parse_json_document("nope", "x", "see docs/camera.md"); }).find("; see docs/camera.md"),
            std::string::npos);
}

TEST(JsonDocument, DepthIsLimitedAtEveryLevelNotOnlyTheTop) {
  EXPECT_NO_THROW(parse_json_document(nested(kMaxJsonDepth), "x"));
  EXPECT_NE(message_of([] { parse_json_document(nested(kMaxJsonDepth + 1), "x"); }).find("deeper than 64"),
            std::string::npos);
  const std::string inside = "{\"options\": {\"a\": " + nested(100000) + "}}";
  EXPECT_NE(message_of([&] { parse_json_document(inside, "x"); }).find("deeper than"), std::string::npos);
}

TEST(JsonDocument, NumbersBeyondDoubleAreInputErrors) {
  EXPECT_NE(message_of([] { parse_json_document("[1e999]", "params"); }).find("params holds a number out of range"),
            std::string::npos);
  EXPECT_NE(message_of([] { parse_json_document("{\"t\": -1e400}", "x"); }).find("out of range"), std::string::npos);
}

TEST(JsonDocument, WholeNumbersAreCheckedBeforeAnyCast) {
  EXPECT_EQ(json_integer(nlohmann::json(42), "n"), 42);
  EXPECT_EQ(json_integer(nlohmann::json(-3.0), "n"), -3);
  EXPECT_THROW(json_integer(nlohmann::json(1.5), "n"), InputError);
  EXPECT_THROW(json_integer(nlohmann::json(1e20), "n"), InputError);
  EXPECT_THROW(json_integer(nlohmann::json(uint64_t{1} << 63), "n"), InputError);
  EXPECT_THROW(json_integer(nlohmann::json("7"), "n"), InputError);
  EXPECT_THROW(json_integer(nlohmann::json(nullptr), "n"), InputError);
}

TEST(JsonDocument, OnlyRegularFilesAreRead) {
  const auto dir = testing::scratch_dir();
  std::ofstream(dir / "ok.json") << R"({"v": 1})";
  EXPECT_EQ(read_json_file(dir / "ok.json", "test file")["v"], 1);
  EXPECT_NE(message_of([&] { read_json_file(dir / "missing.json", "pose file"); }).find("cannot open pose file"),
            std::string::npos);
  EXPECT_NE(message_of([&] { read_json_file(dir, "pose file"); }).find("is not a regular file"), std::string::npos);
  // A FIFO with no writer would block open() forever: refused before opening, so this returns.
  const auto fifo = dir / "fifo.json";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  auto result = std::async(std::launch::async, [&] { return message_of([&] { read_json_file(fifo, "script"); }); });
  ASSERT_EQ(result.wait_for(std::chrono::seconds(20)), std::future_status::ready) << "reading a FIFO blocked";
  EXPECT_NE(result.get().find("is not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace skelnav
