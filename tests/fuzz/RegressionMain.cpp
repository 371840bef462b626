// chute_fuzz_regressions TARGET PATH...: runs every file of each PATH (a folder, or one file)
// through the fuzz target TARGET, compiled here without libFuzzer and without sanitizers, so
// that the default test suite replays the seed corpus and every kept crash. A crash, an
// uncaught exception or a broken invariant ends the process abnormally; a missing PATH is
// skipped (a target with no kept crash has no regressions folder).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#define CHUTE_FUZZ_TARGET(name)                                                                    \
  extern "C" int chute_fuzz_replay_##name(const std::uint8_t* data, std::size_t size);
#include "fuzz_targets.inc"
#undef CHUTE_FUZZ_TARGET

namespace fs = std::filesystem;

namespace {
struct Target {
  const char* name;
  int (*run)(const std::uint8_t*, std::size_t);
};

constexpr Target kTargets[] = {
#define CHUTE_FUZZ_TARGET(name) {#name, chute_fuzz_replay_##name},
#include "fuzz_targets.inc"
#undef CHUTE_FUZZ_TARGET
};

int usage() {
  std::fprintf(stderr, "usage: chute_fuzz_regressions TARGET PATH...\ntargets:");
  for (const Target& t : kTargets)
    std::fprintf(stderr, " %s", t.name);
  std::fprintf(stderr, "\n");
  return 2;
}
} // namespace

int main(int argc, char** argv) {
  if (argc < 2)
    return usage();
  const Target* target = nullptr;
  for (const Target& t : kTargets)
    if (std::strcmp(t.name, argv[1]) == 0)
      target = &t;
  if (!target)
    return usage();
  std::vector<fs::path> files;
  for (int a = 2; a < argc; ++a) {
    const fs::path p(argv[a]);
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.')
          files.push_back(e.path());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::printf("%s: %s: not there, skipped\n", target->name, p.c_str());
    }
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "%s: cannot read\n", f.c_str());
      return 1;
    }
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::printf("%s: %s (%zu bytes)\n", target->name, f.c_str(), bytes.size());
    std::fflush(stdout);
    target->run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("%s: %zu inputs, none crashed\n", target->name, files.size());
  return 0;
}
