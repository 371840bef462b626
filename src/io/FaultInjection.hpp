// Test-only fault injection: kills a whole run with SIGKILL at an exact, reproducible moment, so
// that the kill matrix (tests/KillMatrixTest.cpp) reaches every stage. Off unless set:
//   CHUTE_FAULT=step:S          when any process of the run has just taken step S
//   CHUTE_FAULT=write:N:TEXT    in the N-th atomic write whose path contains TEXT, after its
//                               temporary file is whole and before the rename
//   CHUTE_FAULT_TRACE=FILE      appends "PID stage STEP STEPS STAGE" at each stretch of steps
//                               (from step STEP, STEPS of them) and
//                               "PID write PATH" at each atomic write (what the kills aim at)
// "The run" is the first process that saw the setting and every process it starts (branches).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace chute::fault {

namespace detail {
extern std::int64_t killStep; // -1: off
}

// Kills the run's first process and then this one.
[[noreturn]] void killRun();

// After every step (one comparison when off).
inline void afterStep(std::int64_t step) {
  if (step == detail::killStep) [[unlikely]]
    killRun();
}
void stageBegins(std::int64_t step, std::int64_t steps, std::string_view stage);
void beforeRename(const std::string& path);

} // namespace chute::fault
