// A scope with a given OpenMP thread count, put back when the scope ends, also when an ASSERT
// leaves a test early (so no test runs with a thread count another one set).
#pragma once

#include <omp.h>

namespace chute::test {

class OmpThreads {
public:
  explicit OmpThreads(int n) : saved_(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~OmpThreads() { omp_set_num_threads(saved_); }
  OmpThreads(const OmpThreads&) = delete;
  OmpThreads& operator=(const OmpThreads&) = delete;

  // Another count inside the same scope; the end of the scope still restores the first one.
  void set(int n) { omp_set_num_threads(n); }

private:
  int saved_;
};

} // namespace chute::test
