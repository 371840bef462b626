// The hot loop of the force computation: per-pair contact forces evaluated with SIMD and summed
// onto the particles block by block.
#pragma once

#include <vector>

#include "model/ExternalForce.hpp"
#include "model/HertzHistoryForce.hpp"
#include "neighbours/ContactHistory.hpp"
#include "neighbours/VerletList.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

// The force on i[k] and the torque on each member of every touching pair k of the last
// evaluation, stored compactly: pair k's entry is position[k], meaningful only where flag[k] is
// 1 (the pair touches). active[position[k]] == k for a touching pair.
struct PairForceArrays {
  AlignedVector<double> fx, fy, fz, tx, ty, tz;
  // Scratch kept between steps so the hot path allocates nothing.
  AlignedVector<std::uint32_t> active, flag, position;
  std::vector<std::uint32_t> blockTouching; // touching pairs per block
  std::size_t touchingPairs = 0;
  // Scratch of the benchmarks' flat evaluation (computePairForces) alone.
  AlignedVector<std::uint32_t> flatCandidates;
  std::vector<std::uint32_t> flatOffsets;
  void resize(std::size_t pairs);
  std::size_t bytes() const {
    return heapBytes(fx, fy, fz, tx, ty, tz, active, flag, position, blockTouching, flatCandidates,
                     flatOffsets);
  }
};

// The contact forces of a step: evaluates the law for every pair, advances its history, stores
// each touching pair's force in `pairs`, and overwrites store.f and store.t with their sums.
// The sum follows the list's blocks (see VerletList): a thread adds only to the particles of the
// block it holds, without atomics, and each particle adds its pairs in an order fixed by the
// list, the same for any thread count. The law runs as a SIMD loop over a block's touching
// pairs; the sum onto particles is a plain loop, because on AVX2 (no scatter instruction) a SIMD
// scatter over conflict-free colour groups measured slower (BM_ContactForces, README).
// With `external`, each block then adds the external forces of its particles (gravity, damping,
// the plate: ExternalForce) in the same pass, so that store.f and store.t hold the total.
void computeContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                          const VerletList& list, ContactHistory& history, PairForceArrays& pairs,
                          const ExternalForce* external = nullptr);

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
