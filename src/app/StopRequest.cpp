// The signal handlers of a graceful stop: they only record the signal (async-signal-safe).
#include "app/StopRequest.hpp"

#include <csignal>
#include <cstring>

#include <fmt/format.h>

namespace chute {

namespace {
volatile std::sig_atomic_t requested = 0;

void onStopSignal(int signal) {
  if (requested != 0) {
    // The second signal: stop now, as if no handler were there.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  requested = signal;
}
} // namespace

void installStopHandlers() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0; // no SA_RESTART: a blocking wait returns with EINTR
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

int stopSignal() {
  return requested;
}

std::string signalName(int signal) {
  return signal == SIGTERM  ? "SIGTERM"
         : signal == SIGINT ? "SIGINT"
                            : fmt::format("signal {}", signal);
}

} // namespace chute
