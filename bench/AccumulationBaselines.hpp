// Benchmark-only ways of summing pair forces onto particles, the baselines the production
// block-owned sum (kernels/BlockedKernel.cpp) must beat. None is used by the program.
#pragma once

#include <vector>

#include "kernels/ContactKernel.hpp"
#include "neighbours/ContactHistory.hpp"

namespace chute::bench {

// Every pair adds to both particles with `omp atomic`: the textbook shared-memory scatter.
// The summation order depends on thread timing, so results are not reproducible.
void accumulateAtomic(const VerletList& list, const PairForceArrays& pairs, ParticleStore& store);

// The LAMMPS OPENMP way: each thread scatters into its own copy of the force and torque arrays,
// then the copies are reduced. Costs 6 doubles per particle per thread.
struct PrivateArrays {
  std::vector<double> buffer; // threads x 6 x n
};
void accumulatePrivate(const VerletList& list, const PairForceArrays& pairs, ParticleStore& store,
                       PrivateArrays& scratch);

// Per-particle gather through first-member and second-member pair indices (the production path
// of chute before the block-owned sum): reproducible, but reads every list pair, touching or not.
struct GatherIndex {
  std::vector<std::uint32_t> firstBegin, secondBegin, secondPairs;
};
GatherIndex buildGatherIndex(const VerletList& list, std::size_t n);
// Only touching pairs have force entries, so the gather skips the others by pairs.flag.
void accumulateGather(const VerletList& list, const GatherIndex& index,
                      const PairForceArrays& pairs, ParticleStore& store);

} // namespace chute::bench
