// Starting this program as a child process with its log and thread count, and waiting for one.
#include "app/ProcessPool.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

extern char** environ;

namespace chute {

bool ChildExit::succeeded() const {
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

int ChildExit::exitCode() const {
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string ChildExit::reason() const {
  return WIFEXITED(status) ? fmt::format("exit code {}", WEXITSTATUS(status))
                           : fmt::format("killed by signal {}", WTERMSIG(status));
}

pid_t startSelf(const std::vector<std::string>& args, const std::filesystem::path& log, int threads,
                const std::string& what) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0)
      env.emplace_back(*e);
  env.push_back(fmt::format("OMP_NUM_THREADS={}", threads));
  std::vector<char*> argv, envp;
  static char exe[] = "/proc/self/exe";
  argv.push_back(exe);
  for (const auto& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (auto& e : env)
    envp.push_back(e.data());
  envp.push_back(nullptr);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (out < 0)
    throw std::runtime_error(
        fmt::format("{}: cannot open: {}", log.string(), std::strerror(errno)));
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec. The child dies with its parent (what
    // it was doing must be something it can continue, as a branch from its checkpoint).
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent)
      ::_exit(127);
    // A group of its own: a terminal's Ctrl-C reaches the parent alone, which passes one SIGTERM
    // on (a second signal would stop the child at once, before its checkpoint).
    ::setpgid(0, 0);
    if (in >= 0)
      ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execve(exe, argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(out);
  if (in >= 0)
    ::close(in);
  if (pid < 0)
    throw std::runtime_error(fmt::format("cannot start {}: {}", what, std::strerror(errno)));
  return pid;
}

pid_t waitForAnyChild(ChildExit& ended, const std::string& what,
                      const std::function<void()>& onSignal) {
  for (;;) {
    const pid_t pid = ::waitpid(-1, &ended.status, 0);
    if (pid >= 0)
      return pid;
    if (errno != EINTR)
      throw std::runtime_error(fmt::format("waiting for {}: {}", what, std::strerror(errno)));
    onSignal();
  }
}

std::string lastLine(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    const auto cr = line.rfind('\r'); // a progress bar redraws its line
    if (cr != std::string::npos)
      line = line.substr(cr + 1);
    if (line.find_first_not_of(" \t") != std::string::npos)
      last = line;
  }
  return last;
}

} // namespace chute
