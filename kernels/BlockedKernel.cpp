// The production contact kernel: the law as a SIMD loop over each block's touching pairs, summed
// block by block without atomics.
#include <algorithm>

#include <omp.h>

#include "kernels/ContactKernel.hpp"
#include "kernels/PairData.hpp"
#include "parallel/ThreadShare.hpp"

namespace chute {

#if defined(CHUTE_LAW_AVX512)
// The law of a block's touching pairs, 8 wide: the rest of the kernel stays AVX2, whose loads
// through indices are faster than AVX-512's gathers on the AMD EPYC measured.
template <class Real, bool Advance>
[[gnu::noinline, gnu::target("avx512f,avx512dq,avx512vl")]] void
lawAvx512(const PairData& d, std::ptrdiff_t m0, std::ptrdiff_t m1) {
  d.template evaluateStaged<Real, Advance>(m0, m1);
}
#endif

// The terms of touching pairs [m0, m1) added onto their spheres in pair order; a second member
// at or past s1 is in a later block, which adds that share itself. The columns are distinct
// arrays (restrict), so the loads of a pair need not wait for the stores of the one before to
// other columns; the adds per sphere and column stay in pair order, so the same bits.
[[gnu::always_inline]] inline void
sumInPairOrder(const PairData& d, const std::uint32_t* __restrict active, std::ptrdiff_t m0,
               std::ptrdiff_t m1, std::uint32_t s1, double* __restrict fx, double* __restrict fy,
               double* __restrict fz, double* __restrict tx, double* __restrict ty,
               double* __restrict tz) {
  const std::uint32_t* __restrict pi = d.pi, * __restrict pj = d.pj;
  const double* __restrict ofx = d.ofx, * __restrict ofy = d.ofy, * __restrict ofz = d.ofz;
  const double* __restrict otx = d.otx, * __restrict oty = d.oty, * __restrict otz = d.otz;
  for (std::ptrdiff_t m = m0; m < m1; ++m) {
    const std::uint32_t k = active[m], a = pi[k], b = pj[k];
    const double gx = ofx[m], gy = ofy[m], gz = ofz[m], hx = otx[m], hy = oty[m], hz = otz[m];
    fx[a] += gx, fy[a] += gy, fz[a] += gz, tx[a] += hx, ty[a] += hy, tz[a] += hz;
    if (b < s1)
      fx[b] -= gx, fy[b] -= gy, fz[b] -= gz, tx[b] += hx, ty[b] += hy, tz[b] += hz;
  }
}

#if defined(CHUTE_LAW_AVX512)
// With the 8-wide law and up to this many spheres, the touching test and the law's staging read
// per-sphere records (1.9 MB at most: the two L2 caches of the AMD EPYC measured); beyond, packing
// them each step costs more than they save, and both read the columns. The 4-wide law gains
// nothing from them (docs/performance.md). The same bits either way.
constexpr std::ptrdiff_t kRecordsUpTo = 20000;
#endif

// Production: evaluates and sums block by block. A thread that takes a block (stealing
// schedule) tests, compacts, evaluates and sums that block's pairs and writes only that block's
// particles, so no sum depends on which thread did what, and the block's data stay in cache
// from the touching test to the sum. The law is one SIMD loop over the block's touching pairs;
// the sum onto particles is then a plain loop in pair order (on AVX2, which has no scatter
// instruction, a SIMD scatter over conflict-free colour groups measured slower: docs/
// performance.md). A second pass adds the cross-block shares, block by block, again writing only
// that block's particles. With the 8-wide law and at most kRecordsUpTo spheres, each sphere's
// position, velocity and spin are first packed into one 96-byte record (PairData::rec), so that the
// touching test and the law's staging load a member as a few vectors, not as scalars from ten
// columns.
template <class Real>
void blockedContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                          const VerletList& list, ContactHistory& history, PairForceArrays& out,
                          const ExternalForce* external) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  PairData d = pairData(law, store, box, list, history, out);
#if defined(CHUTE_LAW_AVX512)
  const bool useRecords = n <= kRecordsUpTo;
  if (useRecords) {
    if (out.records.size() < 12 * static_cast<std::size_t>(n))
      out.records.resize(12 * static_cast<std::size_t>(n));
    d.rec = out.records.data();
  }
#endif
  const std::uint32_t* pj = d.pj;
  std::uint32_t* active = out.active.data();
  std::uint32_t* flag = out.flag.data();
  std::uint32_t* position = out.position.data();
  double *fx = store.fx.data(), *fy = store.fy.data(), *fz = store.fz.data();
  double *tx = store.tx.data(), *ty = store.ty.data(), *tz = store.tz.data();
  const std::uint32_t* bpb = list.blockPairBegin.data();
  const std::uint32_t* xb = list.crossBegin.data();
  const std::uint32_t* xp = list.crossPairs.data();
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>(list.blocks());
  const std::ptrdiff_t kBlock = static_cast<std::ptrdiff_t>(list.blockSlots);
  const bool advance = law.advance > 0.0;
  std::vector<std::uint32_t>& touching = out.blockTouching;
  touching.resize(static_cast<std::size_t>(blocks));

  // Each thread starts on a run of consecutive blocks holding about its share of the pairs, and
  // adds the cross shares of the same blocks, whose particles it has just summed.
  const std::ptrdiff_t pairs = blocks > 0 ? bpb[blocks] : 0;
  const auto split = [&](int s, int shares) {
    const std::ptrdiff_t target = pairs * s / shares;
    return static_cast<std::ptrdiff_t>(std::lower_bound(bpb, bpb + blocks, target) - bpb);
  };
  const int threads = omp_get_max_threads();
  StealingSchedule ownBlocks(blocks, threads, split), crossBlocks(blocks, threads, split);
#pragma omp parallel
  {
#if defined(CHUTE_LAW_AVX512)
    if (useRecords) {
      const IndexRange share = threadShare(n);
      packRecords(d, share.begin, share.end, out.records.data());
#pragma omp barrier // a pair's second member may be in another thread's share
    }
#endif
    auto own = ownBlocks.taker(), cross = crossBlocks.taker();
    std::ptrdiff_t blk = 0;
    while (own.claim(blk)) {
      const std::ptrdiff_t s0 = blk * kBlock, s1 = std::min(n, s0 + kBlock);
      const std::ptrdiff_t k0 = bpb[blk], k1 = bpb[blk + 1];
#pragma omp simd
      for (std::ptrdiff_t p = s0; p < s1; ++p)
        fx[p] = fy[p] = fz[p] = tx[p] = ty[p] = tz[p] = 0.0;
      markTouching(d, flag, k0, k1);
      // The block's touching pairs go to active[k0 ..), the block's own part of the array.
      const std::ptrdiff_t last = k0 + compactTouching(d, flag, k0, k1, active + k0, position,
                                                       static_cast<std::uint32_t>(k0));
      touching[static_cast<std::size_t>(blk)] = static_cast<std::uint32_t>(last - k0);
#if defined(CHUTE_LAW_AVX512)
      if (advance)
        lawAvx512<Real, true>(d, k0, last);
      else
        lawAvx512<Real, false>(d, k0, last);
#else
      if (advance) {
#pragma omp simd
        for (std::ptrdiff_t m = k0; m < last; ++m)
          d.template evaluate<Real, true>(m);
      } else {
#pragma omp simd
        for (std::ptrdiff_t m = k0; m < last; ++m)
          d.template evaluate<Real, false>(m);
      }
#endif
      sumInPairOrder(d, active, k0, last, static_cast<std::uint32_t>(s1), fx, fy, fz, tx, ty, tz);
    }
    // Each block adds the shares of the cross pairs reaching into it, in ascending pair order,
    // and then the external forces of its particles, whose contact sums are now complete. The
    // shares come from other blocks' entries, so all blocks must be done first.
#pragma omp barrier
    while (cross.claim(blk)) {
      for (std::uint32_t q = xb[blk]; q < xb[blk + 1]; ++q) {
        const std::uint32_t k = xp[q], b = pj[k], m = position[k];
        const bool on = flag[k] != 0; // entry m belongs to another pair if k does not touch
        fx[b] -= on ? d.ofx[m] : 0.0;
        fy[b] -= on ? d.ofy[m] : 0.0;
        fz[b] -= on ? d.ofz[m] : 0.0;
        tx[b] += on ? d.otx[m] : 0.0;
        ty[b] += on ? d.oty[m] : 0.0;
        tz[b] += on ? d.otz[m] : 0.0;
      }
      if (external) {
        const ExternalForce g = *external;
        const std::ptrdiff_t s0 = blk * kBlock, s1 = std::min(n, s0 + kBlock);
#pragma omp simd
        for (std::ptrdiff_t p = s0; p < s1; ++p)
          g.addTo(d.im[p], d.z[p], d.vx[p], d.vy[p], d.vz[p], d.wx[p], d.wy[p], d.wz[p], fx[p],
                  fy[p], fz[p], tx[p], ty[p], tz[p]);
      }
    }
  }
  std::size_t total = 0;
  for (const std::uint32_t c : touching)
    total += c;
  out.touchingPairs = total;
}

template void blockedContactForces<double>(const ContactLaw&, ParticleStore&, const PeriodicBox&,
                                           const VerletList&, ContactHistory&, PairForceArrays&,
                                           const ExternalForce*);
// The mixed-precision study of bench/ (the law in float on double separations and sums).
template void blockedContactForces<float>(const ContactLaw&, ParticleStore&, const PeriodicBox&,
                                          const VerletList&, ContactHistory&, PairForceArrays&,
                                          const ExternalForce*);

} // namespace chute
