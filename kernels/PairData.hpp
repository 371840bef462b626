// The pieces of the contact loop that the production kernel and the benchmarks' variants share:
// pointers into the arrays, the law on one touching pair, the touching test and its compaction.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/ContactKernel.hpp"

namespace chute {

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
  template <class Real, bool Advance> [[gnu::always_inline]] void evaluate(std::ptrdiff_t m) const {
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

inline PairData pairData(const ContactLaw& law, const ParticleStore& store, const PeriodicBox& box,
                         const VerletList& list, ContactHistory& history, PairForceArrays& out) {
  return PairData{list.i.data(),
                  list.j.data(),
                  out.active.data(),
                  store.x.data(),
                  store.y.data(),
                  store.z.data(),
                  store.vx.data(),
                  store.vy.data(),
                  store.vz.data(),
                  store.wx.data(),
                  store.wy.data(),
                  store.wz.data(),
                  store.invMass.data(),
                  history.sx.data(),
                  history.sy.data(),
                  history.sz.data(),
                  history.touching.data(),
                  history.plastic.data(),
                  out.fx.data(),
                  out.fy.data(),
                  out.fz.data(),
                  out.tx.data(),
                  out.ty.data(),
                  out.tz.data(),
                  box,
                  law};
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
[[gnu::always_inline]] inline std::uint32_t
compactTouching(const PairData& d, const std::uint32_t* flag, std::ptrdiff_t k0, std::ptrdiff_t k1,
                std::uint32_t* out, std::uint32_t* position, std::uint32_t base) {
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

} // namespace chute
