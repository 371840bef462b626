// The contact-force kernel: plain loops over contiguous pair and particle arrays.
#include "kernels/PairForces.hpp"

#include <algorithm>

#include <omp.h>

#include "parallel/ThreadShare.hpp"

namespace chute {

void PairForceArrays::resize(std::size_t pairs) {
  for (auto* c : {&fx, &fy, &fz, &tx, &ty, &tz})
    c->resize(pairs);
  active.resize(pairs);
  flag.resize(pairs);
  position.resize(pairs);
}

namespace {
// Pointers into the particle, list and history arrays, and the law on one touching pair.
struct PairData {
  const std::uint32_t *pi, *pj, *active;
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *im;
  double *sx, *sy, *sz, *touch, *plast;
  double *ofx, *ofy, *ofz, *otx, *oty, *otz;
  PeriodicBox box;
  ContactLaw law;

  // Touching pair m of the compact list (pair k = active[m]): its result goes to entry m, so
  // that SIMD lanes store contiguously.
  // MEM: 2 x 10 gathered doubles + 5 history doubles in, 11 doubles out per touching pair.
  // Advance = false is the setup pass, which leaves the history alone (and does not read the
  // flags it would overwrite).
  template <class Real, bool Advance>
  [[gnu::always_inline]] void evaluate(std::ptrdiff_t m) const {
    const std::uint32_t k = active[m];
    const std::uint32_t a = pi[k], b = pj[k];
    ContactInput in;
    in.dx = box.wrapDx(x[a] - x[b]);
    in.dy = box.wrapDy(y[a] - y[b]);
    in.dz = z[a] - z[b];
    in.vx = vx[a] - vx[b];
    in.vy = vy[a] - vy[b];
    in.vz = vz[a] - vz[b];
    in.wix = wx[a];
    in.wiy = wy[a];
    in.wiz = wz[a];
    in.wjx = wx[b];
    in.wjy = wy[b];
    in.wjz = wz[b];
    in.meff = 1.0 / (std::max(im[a], law.bedInvMass) + std::max(im[b], law.bedInvMass));
    ContactOutput o;
    ContactState next;
    contactForce<Real>(law, in, sx[k], sy[k], sz[k], o, next);
    if constexpr (Advance) {
      sx[k] = next.sx;
      sy[k] = next.sy;
      sz[k] = next.sz;
      touch[k] = next.touching;
      plast[k] = next.plastic;
    }
    ofx[m] = o.fx;
    ofy[m] = o.fy;
    ofz[m] = o.fz;
    otx[m] = o.tx;
    oty[m] = o.ty;
    otz[m] = o.tz;
  }
};

PairData pairData(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                  const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  return PairData{list.i.data(),      list.j.data(),       out.active.data(),  store.x.data(),
                  store.y.data(),     store.z.data(),      store.vx.data(),    store.vy.data(),
                  store.vz.data(),    store.wx.data(),     store.wy.data(),    store.wz.data(),
                  store.invMass.data(), history.sx.data(), history.sy.data(), history.sz.data(),
                  history.touching.data(), history.plastic.data(), out.fx.data(), out.fy.data(),
                  out.fz.data(),      out.tx.data(),       out.ty.data(),      out.tz.data(),
                  box,                law};
}

// The touching test of pairs [k0, k1). It vectorises, where a branch on it would mispredict on
// about half the pairs.
[[gnu::always_inline]] inline void markTouching(const PairData& d, std::uint32_t* flag,
                                                std::ptrdiff_t k0, std::ptrdiff_t k1) {
  const std::uint32_t *pi = d.pi, *pj = d.pj;
  const double *x = d.x, *y = d.y, *z = d.z;
  const PeriodicBox box = d.box;
#pragma omp simd
  for (std::ptrdiff_t k = k0; k < k1; ++k) {
    const std::uint32_t a = pi[k], b = pj[k];
    const double dx = box.wrapDx(x[a] - x[b]), dy = box.wrapDy(y[a] - y[b]), dz = z[a] - z[b];
    flag[k] = dx * dx + dy * dy + dz * dz < kDiameter * kDiameter ? 1 : 0;
  }
}

// Writes the touching pairs of [k0, k1), ascending, to out[0 ..) and returns their number; pair
// k's place is base + (its index in out), recorded in position[k] for every pair of the range
// (for one that does not touch it is a harmless in-range index). A pair that does not touch
// keeps zero history, so only a contact that has just opened (rare, so the branch predicts
// well) needs its history reset.
[[gnu::always_inline]] inline std::uint32_t compactTouching(const PairData& d,
                                                            const std::uint32_t* flag,
                                                            std::ptrdiff_t k0, std::ptrdiff_t k1,
                                                            std::uint32_t* out,
                                                            std::uint32_t* position,
                                                            std::uint32_t base) {
  const bool advance = d.law.advance > 0.0;
  std::uint32_t count = 0;
  for (std::ptrdiff_t k = k0; k < k1; ++k) {
    out[count] = static_cast<std::uint32_t>(k);
    position[k] = base + count;
    count += flag[k];
    if (advance && flag[k] == 0 && d.touch[k] != 0.0)
      d.sx[k] = d.sy[k] = d.sz[k] = d.touch[k] = d.plast[k] = 0.0;
  }
  return count;
}

// Production: evaluates and sums block by block. A thread that takes a block (stealing
// schedule) tests, compacts, evaluates and sums that block's pairs and writes only that block's
// particles, so no sum depends on which thread did what, and the block's data stay in cache
// from the touching test to the sum. The law is one SIMD loop over the block's touching pairs;
// the sum onto particles is then a plain loop in pair order (see PairForces.hpp for why not a
// SIMD scatter). A second pass adds the cross-block shares, block by block, again writing only
// that block's particles.
template <class Real>
void sumContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                      const VerletList& list, ContactHistory& history, PairForceArrays& out,
                      const ExternalForce* external) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  const PairData d = pairData(law, store, box, list, history, out);
  const std::uint32_t *pi = d.pi, *pj = d.pj;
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
      const std::ptrdiff_t last =
          k0 + compactTouching(d, flag, k0, k1, active + k0, position,
                               static_cast<std::uint32_t>(k0));
      touching[static_cast<std::size_t>(blk)] = static_cast<std::uint32_t>(last - k0);
      if (advance) {
#pragma omp simd
        for (std::ptrdiff_t m = k0; m < last; ++m)
          d.template evaluate<Real, true>(m);
      } else {
#pragma omp simd
        for (std::ptrdiff_t m = k0; m < last; ++m)
          d.template evaluate<Real, false>(m);
      }
      for (std::ptrdiff_t m = k0; m < last; ++m) {
        const std::uint32_t k = active[m], a = pi[k], b = pj[k];
        const double ofx = d.ofx[m], ofy = d.ofy[m], ofz = d.ofz[m];
        const double otx = d.otx[m], oty = d.oty[m], otz = d.otz[m];
        fx[a] += ofx, fy[a] += ofy, fz[a] += ofz, tx[a] += otx, ty[a] += oty, tz[a] += otz;
        if (b < s1) // else a cross pair: its second member's block adds that share below
          fx[b] -= ofx, fy[b] -= ofy, fz[b] -= ofz, tx[b] += otx, ty[b] += oty, tz[b] += otz;
      }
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

// Benchmarks only: the same test, compaction and law over the whole list, compacted into
// active[0 .. touchingPairs) in pair order and evaluated as one flat SIMD loop, without the sum.
void evaluatePairs(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                   const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(list.size());
  const PairData d = pairData(law, store, box, list, history, out);
  out.flatCandidates.resize(list.size());
  std::uint32_t* active = out.active.data();
  std::uint32_t* candidates = out.flatCandidates.data();
  std::uint32_t* flag = out.flag.data();
  std::uint32_t* position = out.position.data();
  std::vector<std::uint32_t>& offset = out.flatOffsets;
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
} // namespace

void computeContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                          const VerletList& list, ContactHistory& history, PairForceArrays& out,
                          const ExternalForce* external) {
  out.resize(list.size());
#ifdef CHUTE_SLOW_PAIR_KERNEL
  // Built only by tools/perf-gate-selftest.sh: a read-only extra pass doubles the kernel's cost
  // (the physics is unchanged), to show that the performance gate catches a slower kernel.
  evaluatePairs(law.setupPass(), store, box, list, history, out);
#endif
  sumContactForces<double>(law, store, box, list, history, out, external);
}

void computeContactForcesFloatLaw(const ContactLaw& law, ParticleStore& store,
                                  const PeriodicBox& box, const VerletList& list,
                                  ContactHistory& history, PairForceArrays& out) {
  out.resize(list.size());
  sumContactForces<float>(law, store, box, list, history, out, nullptr);
}

void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  out.resize(list.size());
  evaluatePairs(law, store, box, list, history, out);
}

} // namespace chute
