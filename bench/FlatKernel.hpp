// Benchmarks only: the production kernel's touching test, compaction and law over the whole list
// as one flat SIMD loop, without the sum onto particles, so that other ways of summing
// (AccumulationBaselines) can be timed after it. The program does not use it.
#pragma once

#include <vector>

#include "kernels/ContactKernel.hpp"

namespace chute::bench {

// Scratch kept between calls so that a timed call allocates nothing.
struct FlatScratch {
  AlignedVector<std::uint32_t> candidates;
  std::vector<std::uint32_t> offsets;
};

// Fills pairs as computeContactForces does (flags, positions, per-pair forces, the history
// advanced), with the touching pairs compacted into pairs.active[0 .. touchingPairs) in pair
// order; store is only read.
void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& pairs,
                       FlatScratch& scratch);

} // namespace chute::bench
