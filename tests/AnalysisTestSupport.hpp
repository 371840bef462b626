// Helpers of the analysis tests: a scope that runs OpenMP serially.
#pragma once

#include "OmpThreads.hpp"

namespace chute::analysis_test {

// Stepping small piles with two threads on a shared two-core machine makes every OpenMP
// barrier wait for a descheduled thread, up to a hundred times slower; the results do not
// depend on the thread count (tests/DeterminismTest.cpp), so the analysis tests step serially.
struct SerialThreads : test::OmpThreads {
  SerialThreads() : OmpThreads(1) {}
};

} // namespace chute::analysis_test
