// Helpers of the analysis tests: a scope that runs OpenMP serially.
#pragma once

#include <omp.h>

namespace chute::analysis_test {

// Stepping small piles with two threads on a shared two-core machine makes every OpenMP
// barrier wait for a descheduled thread, up to a hundred times slower; the results do not
// depend on the thread count (tests/DeterminismTest.cpp), so the analysis tests step serially.
class SerialThreads {
public:
  SerialThreads() : saved_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SerialThreads() { omp_set_num_threads(saved_); }
  SerialThreads(const SerialThreads&) = delete;
  SerialThreads& operator=(const SerialThreads&) = delete;

private:
  int saved_;
};

} // namespace chute::analysis_test
