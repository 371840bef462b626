// Carrying contact history through Verlet list rebuilds and Morton reorders.
#include "neighbours/ContactHistory.hpp"

#include <algorithm>

namespace chute {

void ContactHistory::resize(std::size_t pairs) {
  for (auto* c : {&sx, &sy, &sz, &touching, &plastic})
    c->assign(pairs, 0.0);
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
  for (auto* v : {&a_, &b_})
    v->clear();
  for (auto* v : {&sx_, &sy_, &sz_, &plastic_})
    v->clear();
  for (std::size_t k = 0; k < list.size(); ++k)
    if (history.touching[k] > 0.0) {
      a_.push_back(list.i[k]);
      b_.push_back(list.j[k]);
      sx_.push_back(history.sx[k]);
      sy_.push_back(history.sy[k]);
      sz_.push_back(history.sz[k]);
      plastic_.push_back(history.plastic[k]);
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
