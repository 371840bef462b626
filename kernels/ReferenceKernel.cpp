// The reference contact kernel, the test oracle of every fast one: one plain serial loop over
// the list in pair order, the sums added in that order. Nothing in it is tuned.
#include <algorithm>

#include "kernels/ContactKernel.hpp"

namespace chute {

void referenceContactForces(const ContactLaw& law, ParticleStore& s, const PeriodicBox& box,
                            const VerletList& list, ContactHistory& h, PairForceArrays& out,
                            const ExternalForce* external) {
  const std::size_t n = s.size();
  for (std::size_t p = 0; p < n; ++p)
    s.fx[p] = s.fy[p] = s.fz[p] = s.tx[p] = s.ty[p] = s.tz[p] = 0.0;
  const bool advance = law.advance > 0.0;
  std::uint32_t touching = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::uint32_t a = list.i[k], b = list.j[k];
    ContactInput in{};
    in.dx = box.wrapDx(s.x[a] - s.x[b]);
    in.dy = box.wrapDy(s.y[a] - s.y[b]);
    in.dz = s.z[a] - s.z[b];
    out.flag[k] = in.dx * in.dx + in.dy * in.dy + in.dz * in.dz < kDiameter * kDiameter;
    if (!out.flag[k]) {
      // A contact that has opened forgets its spring.
      if (advance && h.touching[k] != 0.0)
        h.sx[k] = h.sy[k] = h.sz[k] = h.touching[k] = h.plastic[k] = 0.0;
      out.position[k] = 0;
      continue;
    }
    in.vx = s.vx[a] - s.vx[b];
    in.vy = s.vy[a] - s.vy[b];
    in.vz = s.vz[a] - s.vz[b];
    in.wix = s.wx[a], in.wiy = s.wy[a], in.wiz = s.wz[a];
    in.wjx = s.wx[b], in.wjy = s.wy[b], in.wjz = s.wz[b];
    in.meff =
        1.0 / (std::max(s.invMass[a], law.bedInvMass) + std::max(s.invMass[b], law.bedInvMass));
    ContactOutput f{};
    ContactState next{};
    contactForce<double>(law, in, h.sx[k], h.sy[k], h.sz[k], f, next);
    if (advance) {
      h.sx[k] = next.sx, h.sy[k] = next.sy, h.sz[k] = next.sz;
      h.touching[k] = next.touching, h.plastic[k] = next.plastic;
    }
    const std::uint32_t e = touching++;
    out.active[e] = static_cast<std::uint32_t>(k);
    out.position[k] = e;
    out.fx[e] = f.fx, out.fy[e] = f.fy, out.fz[e] = f.fz;
    out.tx[e] = f.tx, out.ty[e] = f.ty, out.tz[e] = f.tz;
    s.fx[a] += f.fx, s.fy[a] += f.fy, s.fz[a] += f.fz;
    s.tx[a] += f.tx, s.ty[a] += f.ty, s.tz[a] += f.tz;
    s.fx[b] -= f.fx, s.fy[b] -= f.fy, s.fz[b] -= f.fz;
    s.tx[b] += f.tx, s.ty[b] += f.ty, s.tz[b] += f.tz;
  }
  out.touchingPairs = touching;
  if (external)
    for (std::size_t p = 0; p < n; ++p)
      external->addTo(s.invMass[p], s.z[p], s.vx[p], s.vy[p], s.vz[p], s.wx[p], s.wy[p], s.wz[p],
                      s.fx[p], s.fy[p], s.fz[p], s.tx[p], s.ty[p], s.tz[p]);
}

} // namespace chute
