// The flat evaluation of the benchmarks: one parallel compaction of the whole list, then one
// SIMD loop over its touching pairs.
#include "FlatKernel.hpp"

#include <omp.h>

#include "kernels/PairData.hpp"

namespace chute::bench {

void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& out,
                       FlatScratch& scratch) {
  out.resize(list.size());
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(list.size());
  const PairData d = pairData(law, store, box, list, history, out);
  scratch.candidates.resize(list.size());
  std::uint32_t* active = out.active.data();
  std::uint32_t* candidates = scratch.candidates.data();
  std::uint32_t* flag = out.flag.data();
  std::uint32_t* position = out.position.data();
  std::vector<std::uint32_t>& offset = scratch.offsets;
  const bool advance = law.advance > 0.0;
#pragma omp parallel
  {
    const int nt = omp_get_num_threads(), tid = omp_get_thread_num();
    const std::size_t me = static_cast<std::size_t>(tid);
#pragma omp single
    offset.assign(static_cast<std::size_t>(nt) + 1, 0);
    const std::ptrdiff_t lo = pairs * tid / nt, hi = pairs * (tid + 1) / nt;
    markTouching(d, flag, lo, hi);
    offset[me + 1] = compactTouching(d, flag, lo, hi, candidates + lo, position, 0);
#pragma omp barrier
#pragma omp single
    for (int t = 0; t < nt; ++t)
      offset[static_cast<std::size_t>(t) + 1] += offset[static_cast<std::size_t>(t)];
    // This thread's touching pairs move up to their place in the whole compact list.
    for (std::uint32_t c = 0; c < offset[me + 1] - offset[me]; ++c) {
      const std::uint32_t k = candidates[lo + c];
      active[offset[me] + c] = k;
      position[k] = offset[me] + c;
    }
#pragma omp barrier
    const std::ptrdiff_t touchingPairs = offset[static_cast<std::size_t>(nt)];
#pragma omp single nowait
    out.touchingPairs = static_cast<std::size_t>(touchingPairs);
    if (advance) {
#pragma omp for simd schedule(static)
      for (std::ptrdiff_t m = 0; m < touchingPairs; ++m)
        d.template evaluate<double, true>(m);
    } else {
#pragma omp for simd schedule(static)
      for (std::ptrdiff_t m = 0; m < touchingPairs; ++m)
        d.template evaluate<double, false>(m);
    }
  }
}

} // namespace chute::bench
