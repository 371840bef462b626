// The settings of FaultInjection.hpp, read once when the program starts.
#include "io/FaultInjection.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <signal.h>
#include <unistd.h>

namespace chute::fault {

namespace detail {
std::int64_t killStep = -1;
}

namespace {
struct Settings {
  std::string writeText; // write:N:TEXT
  long writeCount = 0;   // N (0: off)
  long writesSeen = 0;
  std::string trace;
  pid_t root = 0;

  Settings() {
    const char* fault = std::getenv("CHUTE_FAULT");
    const char* trace_ = std::getenv("CHUTE_FAULT_TRACE");
    if (trace_)
      trace = trace_;
    if (!fault && !trace_)
      return;
    // The first process of the run names itself; the branches it starts inherit the name.
    if (const char* r = std::getenv("CHUTE_FAULT_ROOT"); r && *r) {
      root = static_cast<pid_t>(std::atol(r));
    } else {
      root = ::getpid();
      ::setenv("CHUTE_FAULT_ROOT", std::to_string(root).c_str(), 1);
    }
    const std::string f = fault ? fault : "";
    if (f.rfind("step:", 0) == 0) {
      detail::killStep = std::atoll(f.c_str() + 5);
    } else if (f.rfind("write:", 0) == 0) {
      const std::size_t colon = f.find(':', 6);
      writeCount = std::atol(f.substr(6, colon - 6).c_str());
      writeText = colon == std::string::npos ? "" : f.substr(colon + 1);
    }
  }

  void log(const std::string& line) const {
    if (trace.empty())
      return;
    std::ofstream(trace, std::ios::app) << ::getpid() << ' ' << line << '\n';
  }
};

Settings& settings() {
  static Settings s;
  return s;
}
// Read at start-up, before any branch is started, so that CHUTE_FAULT_ROOT passes on.
const Settings& readAtStart = settings();
} // namespace

void killRun() {
  const pid_t root = settings().root;
  if (root > 0 && root != ::getpid())
    ::kill(root, SIGKILL);
  ::raise(SIGKILL);
  std::abort(); // not reached
}

void stageBegins(std::int64_t step, std::int64_t steps, std::string_view stage) {
  if (!settings().trace.empty())
    settings().log("stage " + std::to_string(step) + ' ' + std::to_string(steps) + ' ' +
                   std::string(stage));
}

void beforeRename(const std::string& path) {
  Settings& s = settings();
  s.log("write " + path);
  if (s.writeCount > 0 && path.find(s.writeText) != std::string::npos &&
      ++s.writesSeen == s.writeCount)
    killRun();
}

} // namespace chute::fault
