// Carrying contact history through Verlet list rebuilds and Morton reorders.
#include "neighbours/ContactHistory.hpp"

#include <algorithm>

#include <omp.h>

#include "parallel/ThreadShare.hpp"

namespace chute {

void ContactHistory::resize(std::size_t pairs) {
  for (auto* c : {&sx, &sy, &sz, &touching, &plastic})
    resizeWithHeadroom(*c, pairs);
    // Zeroed in parallel: at a rebuild every ~13 steps a serial fill left the other thread idle
    // (resize zeroes only a grown tail, serially, and it is small).
#pragma omp parallel
  {
    const IndexRange share = threadShare(static_cast<std::ptrdiff_t>(pairs));
    for (auto* c : {&sx, &sy, &sz, &touching, &plastic})
      std::fill(c->begin() + share.begin, c->begin() + share.end, 0.0);
  }
}

void ContactHistory::reorder(const std::vector<std::uint32_t>& from) {
  for (auto* c : {&sx, &sy, &sz, &touching, &plastic}) {
    AlignedVector<double> moved(from.size());
    for (std::size_t k = 0; k < from.size(); ++k)
      moved[k] = (*c)[from[k]];
    c->swap(moved);
  }
}

void HistoryCarry::collect(const VerletList& list, const ContactHistory& history) {
  // Two passes over static shares of the list: count each share's contacts, then write them at
  // the share's offset. The carried contacts come out in list order for any thread count.
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(list.size());
  std::vector<std::size_t> start;
#pragma omp parallel
  {
    const IndexRange share = threadShare(pairs, 1);
    const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
#pragma omp single
    start.assign(static_cast<std::size_t>(omp_get_num_threads()) + 1, 0);
    std::size_t mine = 0;
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
      mine += history.touching[k] > 0.0;
    start[me + 1] = mine;
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t t = 1; t < start.size(); ++t)
        start[t] += start[t - 1];
      for (auto* v : {&a_, &b_})
        resizeWithHeadroom(*v, start.back());
      for (auto* v : {&sx_, &sy_, &sz_, &plastic_})
        resizeWithHeadroom(*v, start.back());
    }
    std::size_t m = start[me];
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
      if (history.touching[k] > 0.0) {
        a_[m] = list.i[k];
        b_[m] = list.j[k];
        sx_[m] = history.sx[k];
        sy_[m] = history.sy[k];
        sz_[m] = history.sz[k];
        plastic_[m] = history.plastic[k];
        ++m;
      }
  }
}

void HistoryCarry::apply(const VerletList& list, const std::vector<std::uint32_t>* order,
                         ContactHistory& history) {
  history.resize(list.size());
  if (order) {
    newSlot_.resize(order->size());
    for (std::size_t k = 0; k < order->size(); ++k)
      newSlot_[(*order)[k]] = static_cast<std::uint32_t>(k);
  }
  const std::uint32_t* to = order ? newSlot_.data() : nullptr;
  const std::ptrdiff_t carried = static_cast<std::ptrdiff_t>(a_.size());
  // Each contact lands on its own pair of the new list, so the writes never collide. A touching
  // pair is closer than the cutoff, so it is always in the new list; were it not, it would
  // start afresh.
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t m = 0; m < carried; ++m) {
    const std::uint32_t a = to ? to[a_[m]] : a_[m], b = to ? to[b_[m]] : b_[m];
    const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
    for (std::uint32_t k = list.firstBegin[lo]; k < list.firstBegin[lo + 1]; ++k)
      if (list.j[k] == hi) {
        // The shear was oriented for the force on a; the new pair's force is on its first.
        const double sign = a == lo ? 1.0 : -1.0;
        history.sx[k] = sign * sx_[m];
        history.sy[k] = sign * sy_[m];
        history.sz[k] = sign * sz_[m];
        history.touching[k] = 1.0;
        history.plastic[k] = plastic_[m];
        break;
      }
  }
}

} // namespace chute
