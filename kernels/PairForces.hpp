// Hot loops of the force computation: per-pair contact forces, then a per-particle gather.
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
  std::vector<std::uint32_t> active, candidates, threadOffsets;
  void resize(std::size_t pairs);
};

// Evaluates the contact law for every pair and advances its history.
// Reads: positions, velocities, spins, invMass (by slot, gathered); the pair list.
// Writes: pair k's entries of history and out only, so pairs are independent: no races.
void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& out);

// Sums the pair forces onto particles and overwrites store.f and store.t.
// Each particle reads its own pairs in a fixed order (first-member pairs, then second-member
// pairs, each ascending), so the sums are atomic-free and identical for every thread count.
void gatherPairForces(const VerletList& list, const PairForceArrays& pairs, ParticleStore& store);


} // namespace chute
