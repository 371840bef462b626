// Half Verlet list (each pair once) with a skin, stored as flat pair arrays plus per-particle
// indices so that forces can be gathered per particle without atomics.
#pragma once

#include <cstdint>
#include <vector>

#include "neighbours/MortonCellList.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

struct VerletList {
  // Pair k joins slots i[k] < j[k]; pairs are sorted by i, then j. Bed-bed pairs are left out:
  // frozen spheres exert nothing on each other that matters.
  std::vector<std::uint32_t> i, j;
  // Pairs whose first member is slot p: [firstBegin[p], firstBegin[p+1]).
  std::vector<std::uint32_t> firstBegin;
  // Pairs whose second member is slot p: secondPairs[secondBegin[p] .. secondBegin[p+1]).
  std::vector<std::uint32_t> secondBegin, secondPairs;

  std::size_t size() const { return i.size(); }

  // Rebuilds from a freshly sorted cell list: every pair closer than cutoff (nearest image).
  // The result does not depend on the number of threads.
  void build(const ParticleStore& store, const PeriodicBox& box, const MortonCellList& cells,
             double cutoff);
  // Recomputes firstBegin, secondBegin and secondPairs from i and j (for n slots).
  void index(std::size_t n);
};

} // namespace chute
