// The hand-made work sharing of the step loop: every item goes to exactly one thread, whatever
// the team size, and a thread starts on its own share.
#include <gtest/gtest.h>

#include <omp.h>

#include <vector>

#include "parallel/ThreadShare.hpp"

using namespace chute;

namespace {
// How often each item was taken when `threads` threads drain the schedule.
template <class Split>
std::vector<int> takenCounts(std::ptrdiff_t items, int planned, int threads, Split split) {
  std::vector<int> taken(static_cast<std::size_t>(items), 0);
  StealingSchedule schedule(items, planned, split);
#pragma omp parallel num_threads(threads)
  {
    auto taker = schedule.taker();
    std::ptrdiff_t item = 0;
    while (taker.claim(item)) {
#pragma omp atomic
      ++taken[static_cast<std::size_t>(item)];
    }
  }
  return taken;
}
} // namespace

TEST(ThreadShare, StealingScheduleHandsOutEveryItemExactlyOnce) {
  const std::ptrdiff_t items = 1000;
  // Uneven shares, and an empty one, planned for 4 threads and drained by teams of 1 to 8.
  const std::ptrdiff_t bounds[] = {0, 10, 10, 700, items};
  auto split = [&](int s, int) { return bounds[s]; };
  for (int threads : {1, 2, 3, 4, 8}) {
    const std::vector<int> taken = takenCounts(items, 4, threads, split);
    for (std::ptrdiff_t k = 0; k < items; ++k)
      ASSERT_EQ(taken[static_cast<std::size_t>(k)], 1)
          << "item " << k << ", " << threads << " threads";
  }
  // One thread alone takes its own share, then the others' in turn: here everything in order.
  StealingSchedule alone(items, 4, split);
  auto taker = alone.taker();
  std::ptrdiff_t item = 0, expected = 0;
  while (taker.claim(item))
    ASSERT_EQ(item, expected++);
  EXPECT_EQ(expected, items);
}

TEST(ThreadShare, StaticSharesCoverTheRangeInAlignedRuns) {
  for (int threads : {1, 2, 3, 7}) {
    for (std::ptrdiff_t n : {0, 5, 64, 1001}) {
      std::vector<int> taken(static_cast<std::size_t>(n), 0);
      std::vector<std::ptrdiff_t> begins(static_cast<std::size_t>(threads), 0);
#pragma omp parallel num_threads(threads)
      {
        const IndexRange r = threadShare(n, 8);
        begins[static_cast<std::size_t>(omp_get_thread_num())] = r.begin;
        for (std::ptrdiff_t k = r.begin; k < r.end; ++k) {
#pragma omp atomic
          ++taken[static_cast<std::size_t>(k)];
        }
      }
      for (std::ptrdiff_t k = 0; k < n; ++k)
        ASSERT_EQ(taken[static_cast<std::size_t>(k)], 1) << k << " of " << n;
      for (std::ptrdiff_t b : begins)
        EXPECT_TRUE(b % 8 == 0 || b == n) << "a share starts off the 8-item grid";
    }
  }
}

TEST(ThreadShare, ItemCounterHandsOutEveryItemExactlyOnce) {
  for (int threads : {1, 2, 5}) {
    const std::ptrdiff_t items = 777;
    std::vector<int> taken(static_cast<std::size_t>(items), 0);
    ItemCounter counter(items);
#pragma omp parallel num_threads(threads)
    {
      std::ptrdiff_t item = 0;
      while (counter.claim(item)) {
#pragma omp atomic
        ++taken[static_cast<std::size_t>(item)];
      }
    }
    for (std::ptrdiff_t k = 0; k < items; ++k)
      ASSERT_EQ(taken[static_cast<std::size_t>(k)], 1)
          << "item " << k << ", " << threads << " threads";
  }
}
