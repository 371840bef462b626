// The hot loop of the force computation: per-pair contact forces summed onto the particles block
// by block, with SIMD over the coloured groups inside a block.
#pragma once

#include <vector>

#include "model/HertzHistoryForce.hpp"
#include "neighbours/ContactHistory.hpp"
#include "neighbours/VerletList.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

// Force on i[k] and torque on each member of pair k, one entry per Verlet pair; meaningful only
// for the touching pairs (those listed in active).
struct PairForceArrays {
  AlignedVector<double> fx, fy, fz, tx, ty, tz;
  // Scratch kept between steps so the hot path allocates nothing: the touching pairs of the last
  // evaluation, each thread block's candidates, and the blocks' offsets in the compact list.
  // The touching pairs are active[0 .. touchingPairs), ascending; flag[k] is 1 if pair k touches.
  AlignedVector<std::uint32_t> active, candidates, flag;
  std::vector<std::uint32_t> threadOffsets;
  std::size_t touchingPairs = 0;
  void resize(std::size_t pairs);
};

// The contact forces of a step: evaluates the law for every pair, advances its history, stores
// each touching pair's force in `pairs`, and overwrites store.f and store.t with their sums.
// The sum follows the list's blocks and coloured groups (see VerletList): threads and SIMD lanes
// add to disjoint particles without atomics, and each particle adds its pairs in an order fixed
// by the list, the same for any thread count.
void computeContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                          const VerletList& list, ContactHistory& history, PairForceArrays& pairs);

// The mixed-precision study: separations and all sums in double, the law itself in float.
// Benchmarked only (BM_ContactForcesPrecision: about 3% faster, so not adopted and not used by
// the program).
void computeContactForcesFloatLaw(const ContactLaw& law, ParticleStore& store,
                                  const PeriodicBox& box, const VerletList& list,
                                  ContactHistory& history, PairForceArrays& pairs);

// The same evaluation without the sum onto particles (store is only read), so that benchmarks
// can time other ways of summing; the program does not use it.
void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& pairs);

} // namespace chute
