#include "testing/test_support.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <memory>

namespace skelnav::testing {

std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("SKELNAV_DATA_DIR")) return env;
  return SKELNAV_SHARED_DATA_DIR;
}

bool has_shared_data(const std::string& relative) { return std::filesystem::exists(shared_data_dir() / relative); }

std::filesystem::path shared_data(const std::string& relative) { return shared_data_dir() / relative; }

std::filesystem::path scratch_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "no_test";
  for (char& c : name)
    if (c == '/') c = '_';
  const auto dir = std::filesystem::temp_directory_path() / "skelnav-tests" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string shell_quoted(const std::filesystem::path& path) {
  // (Built up in place: "'" + path.string() + "'" draws GCC 12's false -Wrestrict warning.)
  std::string quoted(1, '\'');
  quoted += path.string();
  quoted += '\'';
  return quoted;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

namespace {

CommandResult run_command(const std::string& command) {
  CommandResult result;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe.release());
  result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace

CommandResult run_cli(const std::string& args) {
  return run_command(std::string("'") + SKELNAV_CLI + "' " + args + " 2>&1");
}

CommandResult run_cli_signalled(const std::string& args, const std::string& signal_name, double seconds) {
  return run_command("timeout --preserve-status -s " + signal_name + " " + std::to_string(seconds) + " '" +
                     SKELNAV_CLI + "' " + args + " 2>&1");
}

}  // namespace skelnav::testing
