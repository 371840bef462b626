// Pair-force and coloured accumulation kernels: plain loops over contiguous pair and particle arrays.
#include "kernels/PairForces.hpp"

#include <algorithm>

#include <omp.h>

namespace chute {

void PairForceArrays::resize(std::size_t pairs) {
  for (auto* c : {&fx, &fy, &fz, &tx, &ty, &tz})
    c->resize(pairs);
  active.resize(pairs);
  candidates.resize(pairs);
}

namespace {
void pairLoop(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
              const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  const std::ptrdiff_t pairs = static_cast<std::ptrdiff_t>(list.size());
  const std::uint32_t* pi = list.i.data();
  const std::uint32_t* pj = list.j.data();
  const double *x = store.x.data(), *y = store.y.data(), *z = store.z.data();
  const double *vx = store.vx.data(), *vy = store.vy.data(), *vz = store.vz.data();
  const double *wx = store.wx.data(), *wy = store.wy.data(), *wz = store.wz.data();
  const double* im = store.invMass.data();
  double *sx = history.sx.data(), *sy = history.sy.data(), *sz = history.sz.data();
  double *touch = history.touching.data(), *plast = history.plastic.data();
  double *ofx = out.fx.data(), *ofy = out.fy.data(), *ofz = out.fz.data();
  double *otx = out.tx.data(), *oty = out.ty.data(), *otz = out.tz.data();

  std::uint32_t* active = out.active.data();
  std::uint32_t* candidates = out.candidates.data();
  const bool advance = law.advance > 0.0;
  std::vector<std::uint32_t>& offset = out.threadOffsets;

  // Only about half the list pairs touch: a cheap vectorised pass settles the others and lists
  // the touching ones (in pair order, so the result is the same for any thread count), and the
  // full law runs on those alone.
#pragma omp parallel
  {
    const int nt = omp_get_num_threads(), tid = omp_get_thread_num();
#pragma omp single
    offset.assign(static_cast<std::size_t>(nt) + 1, 0);
    const std::ptrdiff_t lo = pairs * tid / nt, hi = pairs * (tid + 1) / nt;
    std::uint32_t count = 0;
    for (std::ptrdiff_t k = lo; k < hi; ++k) {
      const std::uint32_t a = pi[k], b = pj[k];
      const double dx = box.wrapDx(x[a] - x[b]), dy = box.wrapDy(y[a] - y[b]), dz = z[a] - z[b];
      const bool touching = dx * dx + dy * dy + dz * dz < kDiameter * kDiameter;
      candidates[lo + count] = static_cast<std::uint32_t>(k);
      count += touching ? 1u : 0u;
      if (!touching) {
        ofx[k] = ofy[k] = ofz[k] = otx[k] = oty[k] = otz[k] = 0.0;
        if (advance)
          sx[k] = sy[k] = sz[k] = touch[k] = plast[k] = 0.0;
      }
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
#pragma omp single nowait
    out.touchingPairs = static_cast<std::size_t>(touchingPairs);

    // MEM: 2 x 10 gathered doubles + 5 history doubles in, 11 doubles out per touching pair.
#pragma omp for simd schedule(static)
    for (std::ptrdiff_t m = 0; m < touchingPairs; ++m) {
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
      in.meff = 1.0 / (im[a] + im[b]);
      ContactOutput o;
      evaluateContact(law, in, sx[k], sy[k], sz[k], touch[k], plast[k], o);
      ofx[k] = o.fx;
      ofy[k] = o.fy;
      ofz[k] = o.fz;
      otx[k] = o.tx;
      oty[k] = o.ty;
      otz[k] = o.tz;
    }
  }
}
} // namespace

void computePairForces(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                       const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  out.resize(list.size());
#ifdef CHUTE_SLOW_PAIR_KERNEL
  // Built only by tools/perf-gate-selftest.sh: a read-only extra pass doubles the kernel's cost
  // (the physics is unchanged), to show that the performance gate catches a slower kernel.
  pairLoop(law.setupPass(), store, box, list, history, out);
#endif
  pairLoop(law, store, box, list, history, out);
}

void accumulatePairForces(const VerletList& list, PairForceArrays& pairs, ParticleStore& store) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  const std::size_t colours = list.colours();
  const std::uint32_t* active = pairs.active.data();
  const std::uint32_t* activeEnd = active + pairs.touchingPairs;
  auto& cb = pairs.colourActiveBegin;
  cb.resize(colours + 1);
  for (std::size_t c = 0; c < colours; ++c)
    cb[c] = static_cast<std::uint32_t>(std::lower_bound(active, activeEnd, list.colourBegin[c]) -
                                       active);
  cb[colours] = static_cast<std::uint32_t>(pairs.touchingPairs);

  const std::uint32_t* pi = list.i.data();
  const std::uint32_t* pj = list.j.data();
  const double *pfx = pairs.fx.data(), *pfy = pairs.fy.data(), *pfz = pairs.fz.data();
  const double *ptx = pairs.tx.data(), *pty = pairs.ty.data(), *ptz = pairs.tz.data();
  double *fx = store.fx.data(), *fy = store.fy.data(), *fz = store.fz.data();
  double *tx = store.tx.data(), *ty = store.ty.data(), *tz = store.tz.data();
#pragma omp parallel
  {
#pragma omp for simd schedule(static)
    for (std::ptrdiff_t p = 0; p < n; ++p)
      fx[p] = fy[p] = fz[p] = tx[p] = ty[p] = tz[p] = 0.0;
    for (std::size_t c = 0; c < colours; ++c) {
      const std::ptrdiff_t lo = cb[c], hi = cb[c + 1];
      // The implied barrier at the end of each colour is what makes the next one race-free.
#pragma omp for simd schedule(static)
      for (std::ptrdiff_t m = lo; m < hi; ++m) {
        const std::uint32_t k = active[m];
        const std::uint32_t a = pi[k], b = pj[k];
        fx[a] += pfx[k];
        fy[a] += pfy[k];
        fz[a] += pfz[k];
        fx[b] -= pfx[k];
        fy[b] -= pfy[k];
        fz[b] -= pfz[k];
        tx[a] += ptx[k];
        ty[a] += pty[k];
        tz[a] += ptz[k];
        tx[b] += ptx[k];
        ty[b] += pty[k];
        tz[b] += ptz[k];
      }
    }
  }
}

} // namespace chute
