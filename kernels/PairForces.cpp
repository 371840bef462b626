// Pair-force and gather kernels: plain loops over contiguous pair and particle arrays.
#include "kernels/PairForces.hpp"

namespace chute {

void PairForceArrays::resize(std::size_t pairs) {
  for (auto* c : {&fx, &fy, &fz, &tx, &ty, &tz})
    c->resize(pairs);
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

  // MEM: 2 x 10 gathered doubles + 5 history doubles in, 11 doubles out per pair.
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t k = 0; k < pairs; ++k) {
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

void gatherPairForces(const VerletList& list, const PairForceArrays& pairs, ParticleStore& store) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  const std::uint32_t* fb = list.firstBegin.data();
  const std::uint32_t* sb = list.secondBegin.data();
  const std::uint32_t* sp = list.secondPairs.data();
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
    for (std::uint32_t k = fb[p]; k < fb[p + 1]; ++k) {
      fx += pairs.fx[k];
      fy += pairs.fy[k];
      fz += pairs.fz[k];
      tx += pairs.tx[k];
      ty += pairs.ty[k];
      tz += pairs.tz[k];
    }
    for (std::uint32_t m = sb[p]; m < sb[p + 1]; ++m) {
      const std::uint32_t k = sp[m];
      fx -= pairs.fx[k];
      fy -= pairs.fy[k];
      fz -= pairs.fz[k];
      tx += pairs.tx[k];
      ty += pairs.ty[k];
      tz += pairs.tz[k];
    }
    store.fx[p] = fx;
    store.fy[p] = fy;
    store.fz[p] = fz;
    store.tx[p] = tx;
    store.ty[p] = ty;
    store.tz[p] = tz;
  }
}

} // namespace chute
