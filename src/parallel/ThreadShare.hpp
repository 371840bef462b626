// Work sharing inside an `omp parallel` region by hand, for the step loop's hot regions.
// Debian's LLVM libomp 14 formats a string (vsnprintf, ~1700 instructions) at every
// worksharing-loop start and at every chunk a dynamic loop hands out: 94 times a step at N = 2000
// on 2 threads, 16% of the step's instructions under callgrind.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>

#include <omp.h>

namespace chute {

struct IndexRange {
  std::ptrdiff_t begin, end;
};

// This thread's contiguous share of [0, n) (a static schedule); shares start at multiples of
// `align` so that SIMD loops over them stay aligned.
inline IndexRange threadShare(std::ptrdiff_t n, std::ptrdiff_t align = 8) {
  const std::ptrdiff_t threads = omp_get_num_threads(), me = omp_get_thread_num();
  const std::ptrdiff_t units = (n + align - 1) / align;
  const std::ptrdiff_t lo = units * me / threads * align, hi = units * (me + 1) / threads * align;
  return {std::min(lo, n), std::min(hi, n)};
}

// A dynamic schedule of one item at a time: the threads of a region claim items from one shared
// counter. Which thread takes which item must not matter to the result.
class ItemCounter {
public:
  explicit ItemCounter(std::ptrdiff_t items) : items_(items) {}
  // The next unclaimed item, or false when all are taken.
  bool claim(std::ptrdiff_t& item) {
    item = next_.fetch_add(1, std::memory_order_relaxed);
    return item < items_;
  }

private:
  std::atomic<std::ptrdiff_t> next_{0};
  std::ptrdiff_t items_;
};

// Contiguous shares of the items, one for each thread, which its owner takes in order; a thread
// done with its own share takes from the front of what is left of the others' (libomp runs a
// nonmonotonic dynamic loop much the same way, stealing from the back). Contiguous shares keep
// neighbouring blocks, and so their shared particles, on one thread. Which thread takes which
// item must not matter to the result.
class StealingSchedule {
public:
  static constexpr int kMaxShares = 64; // thread t >= 64 starts on share t mod 64
  // Share s is [split(s, shares), split(s + 1, shares)) for 0 < s < shares - 1; the first
  // starts at 0 and the last ends at `items`. split must be non-decreasing in s, within
  // [0, items].
  template <class Split> StealingSchedule(std::ptrdiff_t items, int threads, Split split) {
    count_ = std::clamp(threads, 1, kMaxShares);
    for (int s = 0; s < count_; ++s) {
      share_[s].next.store(s == 0 ? 0 : split(s, count_), std::memory_order_relaxed);
      share_[s].end = s + 1 == count_ ? items : split(s + 1, count_);
    }
  }

  // One thread's view: its own share first, then the others in turn.
  class Taker {
  public:
    bool claim(std::ptrdiff_t& item) {
      for (int tried = 0; tried < schedule_->count_; ++tried) {
        auto& s = schedule_->share_[at_];
        if (s.next.load(std::memory_order_relaxed) < s.end) {
          item = s.next.fetch_add(1, std::memory_order_relaxed);
          if (item < s.end)
            return true;
        }
        at_ = (at_ + 1) % schedule_->count_;
      }
      return false;
    }

  private:
    friend class StealingSchedule;
    Taker(StealingSchedule* s, int at) : schedule_(s), at_(at) {}
    StealingSchedule* schedule_;
    int at_;
  };
  // Called inside the parallel region, once by each thread.
  Taker taker() { return Taker(this, omp_get_thread_num() % count_); }

private:
  struct alignas(64) Share {
    std::atomic<std::ptrdiff_t> next{0};
    std::ptrdiff_t end = 0;
  };
  Share share_[kMaxShares];
  int count_ = 1;
};

} // namespace chute
