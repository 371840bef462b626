// Carrying contact history through Verlet list rebuilds and Morton reorders.
#include "neighbours/ContactHistory.hpp"

#include <algorithm>
#include <numeric>

namespace chute {

namespace {
std::uint64_t pairKey(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b));
  const auto hi = static_cast<std::uint32_t>(std::max(a, b));
  return static_cast<std::uint64_t>(lo) << 32 | hi;
}
} // namespace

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

void HistoryCarry::collect(const VerletList& list, const ContactHistory& history,
                           const ParticleStore& store) {
  std::vector<std::size_t> live;
  for (std::size_t k = 0; k < list.size(); ++k)
    if (history.touching[k] > 0.0)
      live.push_back(k);
  std::vector<std::uint64_t> keys(live.size());
  for (std::size_t m = 0; m < live.size(); ++m)
    keys[m] = pairKey(store.id[list.i[live[m]]], store.id[list.j[live[m]]]);
  std::vector<std::size_t> order(live.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return keys[a] < keys[b]; });

  key_.resize(live.size());
  sx_.resize(live.size());
  sy_.resize(live.size());
  sz_.resize(live.size());
  plastic_.resize(live.size());
  for (std::size_t m = 0; m < order.size(); ++m) {
    const std::size_t k = live[order[m]];
    // The shear is antisymmetric under i <-> j: store it as seen from the smaller id.
    const double sign = store.id[list.i[k]] < store.id[list.j[k]] ? 1.0 : -1.0;
    key_[m] = keys[order[m]];
    sx_[m] = sign * history.sx[k];
    sy_[m] = sign * history.sy[k];
    sz_[m] = sign * history.sz[k];
    plastic_[m] = history.plastic[k];
  }
}

void HistoryCarry::apply(const VerletList& list, const ParticleStore& store,
                         ContactHistory& history) const {
  history.resize(list.size());
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(list.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < pairs; ++k) {
    const std::int32_t a = store.id[list.i[k]], b = store.id[list.j[k]];
    const std::uint64_t key = pairKey(a, b);
    const auto it = std::lower_bound(key_.begin(), key_.end(), key);
    if (it == key_.end() || *it != key)
      continue;
    const std::size_t m = static_cast<std::size_t>(it - key_.begin());
    const double sign = a < b ? 1.0 : -1.0;
    history.sx[k] = sign * sx_[m];
    history.sy[k] = sign * sy_[m];
    history.sz[k] = sign * sz_[m];
    history.touching[k] = 1.0;
    history.plastic[k] = plastic_[m];
  }
}

} // namespace chute
