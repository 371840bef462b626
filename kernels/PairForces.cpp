// The contact-force kernel: plain loops over contiguous pair and particle arrays.
#include "kernels/PairForces.hpp"

#include <algorithm>

#include <omp.h>

namespace chute {

void PairForceArrays::resize(std::size_t pairs) {
  for (auto* c : {&fx, &fy, &fz, &tx, &ty, &tz})
    c->resize(pairs);
  active.resize(pairs);
  candidates.resize(pairs);
  flag.resize(pairs);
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

  // MEM: 2 x 10 gathered doubles + 5 history doubles in, 11 doubles out per touching pair.
  template <class Real>
  [[gnu::always_inline]] ContactOutput evaluate(std::ptrdiff_t m, std::uint32_t& a,
                                                std::uint32_t& b) const {
    const std::uint32_t k = active[m];
    a = pi[k];
    b = pj[k];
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
    in.meff = 1.0 / (im[a] + im[b]);
    ContactOutput o;
    evaluateContactAs<Real>(law, in, sx[k], sy[k], sz[k], touch[k], plast[k], o);
    ofx[k] = o.fx;
    ofy[k] = o.fy;
    ofz[k] = o.fz;
    otx[k] = o.tx;
    oty[k] = o.ty;
    otz[k] = o.tz;
    return o;
  }
};

// Sum = true also adds every pair to its two particles, colour by colour (production);
// false leaves store.f and store.t alone (for the benchmarks' accumulation baselines).
template <bool Sum, class Real = double>
void pairLoop(const ContactLaw& law, const ParticleStore& store, ParticleStore* sum,
              const PeriodicBox& box, const VerletList& list, ContactHistory& history,
              PairForceArrays& out) {
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(list.size());
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  const PairData d{list.i.data(),     list.j.data(),         out.active.data(),  store.x.data(),
                   store.y.data(),    store.z.data(),        store.vx.data(),    store.vy.data(),
                   store.vz.data(),   store.wx.data(),       store.wy.data(),    store.wz.data(),
                   store.invMass.data(), history.sx.data(),  history.sy.data(), history.sz.data(),
                   history.touching.data(), history.plastic.data(), out.fx.data(), out.fy.data(),
                   out.fz.data(),     out.tx.data(),         out.ty.data(),      out.tz.data(),
                   box,               law};
  const std::uint32_t *pi = d.pi, *pj = d.pj;
  const double *x = d.x, *y = d.y, *z = d.z;
  std::uint32_t* active = out.active.data();
  std::uint32_t* candidates = out.candidates.data();
  std::uint32_t* flag = out.flag.data();
  double *fx = nullptr, *fy = nullptr, *fz = nullptr, *tx = nullptr, *ty = nullptr, *tz = nullptr;
  if constexpr (Sum) {
    fx = sum->fx.data(), fy = sum->fy.data(), fz = sum->fz.data();
    tx = sum->tx.data(), ty = sum->ty.data(), tz = sum->tz.data();
  }
  const bool advance = law.advance > 0.0;
  std::vector<std::uint32_t>& offset = out.threadOffsets;
  const std::uint32_t* bgb = list.blockGroupBegin.data();
  const std::uint32_t* gb = list.groupBegin.data();
  const std::uint32_t* xb = list.crossBegin.data();
  const std::uint32_t* xp = list.crossPairs.data();
  const std::ptrdiff_t blocks = static_cast<std::ptrdiff_t>(list.blocks());
  const std::ptrdiff_t kBlock = static_cast<std::ptrdiff_t>(list.blockSlots);

  // Only about half the list pairs touch: a cheap vectorised pass settles the others and lists
  // the touching ones (in pair order, so the result is the same for any thread count), and the
  // full law runs on those alone. Force entries of pairs that do not touch are left stale.
#pragma omp parallel
  {
    const int nt = omp_get_num_threads(), tid = omp_get_thread_num();
#pragma omp single
    offset.assign(static_cast<std::size_t>(nt) + 1, 0);
    const std::ptrdiff_t lo = pairs * tid / nt, hi = pairs * (tid + 1) / nt;
    // The test vectorises; a branch on it would mispredict on about half the pairs.
#pragma omp simd
    for (std::ptrdiff_t k = lo; k < hi; ++k) {
      const std::uint32_t a = pi[k], b = pj[k];
      const double dx = box.wrapDx(x[a] - x[b]), dy = box.wrapDy(y[a] - y[b]), dz = z[a] - z[b];
      flag[k] = dx * dx + dy * dy + dz * dz < kDiameter * kDiameter ? 1 : 0;
    }
    // A pair that does not touch keeps zero history, so only a contact that has just opened
    // (rare, so the branch predicts well) needs resetting.
    std::uint32_t count = 0;
    for (std::ptrdiff_t k = lo; k < hi; ++k) {
      candidates[lo + count] = static_cast<std::uint32_t>(k);
      count += flag[k];
      if (advance && flag[k] == 0 && d.touch[k] != 0.0)
        d.sx[k] = d.sy[k] = d.sz[k] = d.touch[k] = d.plast[k] = 0.0;
    }
    offset[static_cast<std::size_t>(tid) + 1] = count;
#pragma omp barrier
#pragma omp single
    for (int t = 0; t < nt; ++t)
      offset[static_cast<std::size_t>(t) + 1] += offset[static_cast<std::size_t>(t)];
    // Each block's touching pairs, in order, at the block's place in the compact list.
    std::copy(candidates + lo, candidates + lo + count,
              active + offset[static_cast<std::size_t>(tid)]);
#pragma omp barrier
    const std::ptrdiff_t touchingPairs = offset[static_cast<std::size_t>(nt)];

    if constexpr (Sum) {
#pragma omp single nowait
      out.touchingPairs = static_cast<std::size_t>(touchingPairs);
      // A thread that takes a block writes only that block's particles (dynamic scheduling
      // cannot change any sum); inside a block the groups run in order, each as a SIMD loop
      // whose lanes write disjoint particles.
#pragma omp for schedule(dynamic, 1)
      for (std::ptrdiff_t blk = 0; blk < blocks; ++blk) {
        const std::ptrdiff_t s0 = blk * kBlock, s1 = std::min(n, s0 + kBlock);
#pragma omp simd
        for (std::ptrdiff_t p = s0; p < s1; ++p)
          fx[p] = fy[p] = fz[p] = tx[p] = ty[p] = tz[p] = 0.0;
        const std::uint32_t g0 = bgb[blk], g1 = bgb[blk + 1];
        const std::uint32_t* const end = active + touchingPairs;
        const std::uint32_t* at =
            std::lower_bound(static_cast<const std::uint32_t*>(active), end, gb[g0]);
        for (std::uint32_t g = g0; g < g1; ++g) {
          const std::ptrdiff_t first = at - active;
          at = std::lower_bound(at, end, gb[g + 1]);
          const std::ptrdiff_t last = at - active;
#pragma omp simd
          for (std::ptrdiff_t m = first; m < last; ++m) {
            std::uint32_t a, b;
            const ContactOutput o = d.template evaluate<Real>(m, a, b);
            fx[a] += o.fx;
            fy[a] += o.fy;
            fz[a] += o.fz;
            tx[a] += o.tx;
            ty[a] += o.ty;
            tz[a] += o.tz;
            if (b < s1) {
              fx[b] -= o.fx;
              fy[b] -= o.fy;
              fz[b] -= o.fz;
              tx[b] += o.tx;
              ty[b] += o.ty;
              tz[b] += o.tz;
            }
          }
        }
      }
      // The second members of cross pairs gather their share, in ascending pair order.
#pragma omp for schedule(static)
      for (std::ptrdiff_t p = 0; p < n; ++p) {
        double gfx = 0, gfy = 0, gfz = 0, gtx = 0, gty = 0, gtz = 0;
        for (std::uint32_t q = xb[p]; q < xb[p + 1]; ++q) {
          const std::uint32_t k = xp[q];
          const bool on = flag[k] != 0; // force entries of pairs that do not touch are stale
          gfx -= on ? d.ofx[k] : 0.0;
          gfy -= on ? d.ofy[k] : 0.0;
          gfz -= on ? d.ofz[k] : 0.0;
          gtx += on ? d.otx[k] : 0.0;
          gty += on ? d.oty[k] : 0.0;
          gtz += on ? d.otz[k] : 0.0;
        }
        fx[p] += gfx;
        fy[p] += gfy;
        fz[p] += gfz;
        tx[p] += gtx;
        ty[p] += gty;
        tz[p] += gtz;
      }
    } else {
#pragma omp single nowait
      out.touchingPairs = static_cast<std::size_t>(touchingPairs);
#pragma omp for simd schedule(static)
      for (std::ptrdiff_t m = 0; m < touchingPairs; ++m) {
        std::uint32_t a, b;
        d.template evaluate<Real>(m, a, b);
      }
    }
  }
}
} // namespace

void computeContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                          const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  out.resize(list.size());
#ifdef CHUTE_SLOW_PAIR_KERNEL
  // Built only by tools/perf-gate-selftest.sh: a read-only extra pass doubles the kernel's cost
  // (the physics is unchanged), to show that the performance gate catches a slower kernel.
  pairLoop<false>(law.setupPass(), store, nullptr, box, list, history, out);
#endif
  pairLoop<true>(law, store, &store, box, list, history, out);
}

void computeContactForcesFloatLaw(const ContactLaw& law, ParticleStore& store,
                                  const PeriodicBox& box, const VerletList& list,
                                  ContactHistory& history, PairForceArrays& out) {
  out.resize(list.size());
  pairLoop<true, float>(law, store, &store, box, list, history, out);
}

void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  out.resize(list.size());
  pairLoop<false>(law, store, nullptr, box, list, history, out);
}

} // namespace chute
