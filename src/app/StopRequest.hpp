// A graceful stop on SIGTERM or SIGINT (a cluster pre-empting a job, a user's Ctrl-C): the first
// signal asks the run to write an exact checkpoint after the step under way and exit with
// kExitStopped, so that `chute resume` continues it bit for bit; a second signal stops the
// process at once.
#pragma once

#include <stdexcept>
#include <string>

namespace chute {

// EX_TEMPFAIL of sysexits.h: stopped on request, to be resumed.
inline constexpr int kExitStopped = 75;

// Installs the handlers (without SA_RESTART, so that a wait for child processes returns).
void installStopHandlers();
// The signal that asked for a stop, or 0.
int stopSignal();
inline bool stopRequested() {
  return stopSignal() != 0;
}

// Thrown once the checkpoint is written; main() turns it into one line and kExitStopped.
class StopRequested : public std::runtime_error {
public:
  explicit StopRequested(const std::string& what) : std::runtime_error(what) {}
};

// "SIGTERM", "SIGINT".
std::string signalName(int signal);

} // namespace chute
