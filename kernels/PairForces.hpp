// Hot loops of the force computation: per-pair contact forces, then their colour-by-colour sum
// onto the particles.
#pragma once

#include <vector>

#include "model/HertzHistoryForce.hpp"
#include "neighbours/ContactHistory.hpp"
#include "neighbours/VerletList.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

// Force on i[k] and torque on each member of pair k, one entry per Verlet pair.
struct PairForceArrays {
  std::vector<double> fx, fy, fz, tx, ty, tz;
  // Scratch kept between steps so the hot path allocates nothing: the touching pairs of the last
  // evaluation, each thread block's candidates, and the blocks' offsets in the compact list.
  // The touching pairs are active[0 .. touchingPairs), ascending, and those of colour c start at
  // active[colourActiveBegin[c]].
  std::vector<std::uint32_t> active, candidates, threadOffsets, colourActiveBegin;
  std::size_t touchingPairs = 0;
  void resize(std::size_t pairs);
};

// Evaluates the contact law for every pair and advances its history.
// Reads: positions, velocities, spins, invMass (by slot, gathered); the pair list.
// Writes: pair k's entries of history and out only, so pairs are independent: no races.
void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& out);

// Overwrites store.f and store.t with the sums of the touching pairs' forces and torques.
// Colour by colour: within a colour no slot occurs twice, so the threads (and the SIMD lanes)
// write disjoint particles with no atomics, and every particle adds its pairs in colour order,
// which is the same for any thread count.
void accumulatePairForces(const VerletList& list, PairForceArrays& pairs, ParticleStore& store);


} // namespace chute
