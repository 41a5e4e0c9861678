// skelnav-fuzz-replay FOLDER...: runs every file of FOLDER/<target>/ through that fuzz target
// (targets.hpp), as `make test` does with fuzz/regressions: each past finding must stay fixed.
// Exit 0 when every input was handled (read, or refused with an InputError); 1 when one threw
// anything else; a crash or abort ends the process, naming the input on stderr first.

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "targets.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc < 2) {
    std::fprintf(stderr, "usage: skelnav-fuzz-replay FOLDER... (each holding one subfolder per fuzz target)\n");
    return 2;
  }
  // The memory the fuzzers allow (-rss_limit_mb=2048, with room for the threads' stacks and the
  // libraries), as an address-space limit: an allocation a header's sizes ask for before the data
  // is there then fails here too, instead of passing on a machine that overcommits.
  const rlimit limit{rlim_t{4} << 30, rlim_t{4} << 30};
  setrlimit(RLIMIT_AS, &limit);
  int inputs = 0, failures = 0;
  for (int a = 1; a < argc; ++a) {
    for (const auto& target : skelnav::fuzz::kTargets) {
      const fs::path dir = fs::path(argv[a]) / target.name;
      if (!fs::is_directory(dir)) continue;
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(dir))
        if (entry.is_regular_file()) files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& file : files) {
        std::ifstream in(file, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::fprintf(stderr, "%s %s\n", target.name, file.filename().c_str());
        try {
          target.run(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "  FAILED: not an InputError but: %s\n", e.what());
          ++failures;
        }
        ++inputs;
      }
    }
  }
  std::printf("skelnav-fuzz-replay: %d inputs, %d failures\n", inputs, failures);
  return failures == 0 ? 0 : 1;
}
