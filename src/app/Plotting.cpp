// Finding the plotting tools and a Python to run them, then running them as a child process.
#include "app/Plotting.hpp"

#include <cstdlib>
#include <iostream>
#include <optional>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <fmt/format.h>

extern char** environ;

namespace chute {

namespace fs = std::filesystem;

namespace {

// The tool's exit code when its Python has no matplotlib (tools/chute-tools); it has then said
// so itself in one line.
constexpr int kNoMatplotlib = 3;

// Runs argv[0] (searched on PATH) with stdout discarded, stderr shown unless `quiet`; returns
// its exit code, or -1 when it could not be started or did not exit normally.
int runChild(const std::vector<std::string>& args, bool quiet) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  if (quiet)
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<char*> argv;
  for (const auto& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int started = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (started != 0)
    return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status))
    return -1;
  return WEXITSTATUS(status);
}

std::optional<std::string> findPython() {
  if (const char* chosen = std::getenv("CHUTE_PYTHON"); chosen && *chosen)
    return std::string(chosen);
  for (const char* candidate : {"python3", "/usr/bin/python3"})
    if (runChild({candidate, "-c", "import matplotlib"}, true) == 0)
      return std::string(candidate);
  return std::nullopt;
}

std::optional<fs::path> findTools() {
  if (const char* dir = std::getenv("CHUTE_TOOLS_DIR"); dir && *dir)
    return fs::path(dir) / "chute-tools";
  std::error_code ec;
  fs::path at = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (int up = 0; !ec && up < 3 && !at.empty(); ++up, at = at.parent_path())
    if (fs::exists(at / "tools" / "chute-tools"))
      return at / "tools" / "chute-tools";
  return std::nullopt;
}

} // namespace

bool drawPlots(const std::string& subcommand, const fs::path& runDir) {
  // Looked up once: a sweep draws several times, and a missing Python is said once.
  static const std::optional<std::string> python = findPython();
  static const std::optional<fs::path> tools = findTools();
  static bool told = false;
  if (!python || !tools) {
    if (!told)
      std::cerr << (python ? "chute: plots skipped: tools/chute-tools not found beside the "
                             "executable (set CHUTE_TOOLS_DIR)\n"
                           : "chute: plots skipped: no python3 with matplotlib found (Debian: "
                             "apt install python3-matplotlib; or set CHUTE_PYTHON)\n");
    told = true;
    return false;
  }
  const int code = runChild({*python, tools->string(), subcommand, runDir.string()}, false);
  if (code == 0)
    return true;
  if (code != kNoMatplotlib)
    std::cerr << fmt::format("chute: {} failed (exit {}) for {}; the run's results are "
                             "unaffected\n",
                             subcommand, code, runDir.string());
  return false;
}

} // namespace chute
