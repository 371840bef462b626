// Child processes that run this very program, each with its own log and thread count, and the
// wait for whichever ends first. It knows nothing of what the children do.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <signal.h>
#include <sys/types.h>

namespace chute {

// How a child ended, from waitpid's status.
struct ChildExit {
  int status = 0;
  bool succeeded() const;     // exit code 0
  int exitCode() const;       // -1 when killed by a signal
  std::string reason() const; // "exit code 3", "killed by signal 9"
};

// Starts /proc/self/exe with args and OMP_NUM_THREADS=threads, stdin from /dev/null, stdout and
// stderr appended to log. The child dies with this process (SIGTERM). Throws naming the log, or
// `what` ("cannot start WHAT: ...") when it cannot fork.
pid_t startSelf(const std::vector<std::string>& args, const std::filesystem::path& log, int threads,
                const std::string& what);

// Waits for any child of this process; after a signal interrupts the wait, calls onSignal and
// waits again. Throws "waiting for WHAT: ...".
pid_t waitForAnyChild(ChildExit& ended, const std::string& what,
                      const std::function<void()>& onSignal);

// The last line of a log that is not blank, as a progress bar left it (after its last \r).
std::string lastLine(const std::filesystem::path& file);

// The children started through the pool, each with a Tag that says what it is to the caller.
template <class Tag> class ProcessPool {
public:
  // How errors name one child ("a branch process") and all of them ("the branches").
  ProcessPool(std::string one, std::string all) : one_(std::move(one)), all_(std::move(all)) {}

  void start(const std::vector<std::string>& args, const std::filesystem::path& log, int threads,
             Tag tag) {
    running_[startSelf(args, log, threads, one_)] = std::move(tag);
  }
  std::size_t running() const { return running_.size(); }
  // Sends the signal to every child still running.
  void signalAll(int signal) const {
    for (const auto& [pid, tag] : running_)
      ::kill(pid, signal);
  }

  // Waits until one of the pool's children ends (others this process may have are passed over);
  // onSignal runs whenever a signal interrupts the wait.
  std::pair<Tag, ChildExit> waitAny(const std::function<void()>& onSignal = [] {}) {
    for (;;) {
      ChildExit ended;
      const auto it = running_.find(waitForAnyChild(ended, all_, onSignal));
      if (it == running_.end())
        continue;
      std::pair<Tag, ChildExit> done{std::move(it->second), ended};
      running_.erase(it);
      return done;
    }
  }

private:
  std::string one_, all_;
  std::map<pid_t, Tag> running_;
};

} // namespace chute
