// Thermo observables of a simulation state.
#include "sim/Observables.hpp"

#include <algorithm>
#include <cmath>

#include "model/Units.hpp"

namespace chute {

double sphereSlabVolume(double zc, double zlo, double zhi) {
  // Volume of the part of the sphere below height h above its bottom: pi h^2 (3R - h) / 3.
  auto below = [&](double z) {
    const double h = std::clamp(z - (zc - kRadius), 0.0, 2.0 * kRadius);
    return kPi * h * h * (3.0 * kRadius - h) / 3.0;
  };
  return below(zhi) - below(zlo);
}

Observables measure(const Simulation& sim, const BulkRegion& bulk) {
  const ParticleStore& p = sim.particles();
  Observables o;
  double ke = 0, kr = 0, vx = 0, zsum = 0;
  std::size_t mobile = 0;
  o.bedTop = 0.0;
  bool anyBed = false;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!p.isMobile(k)) {
      o.bedTop = anyBed ? std::max(o.bedTop, p.z[k]) : p.z[k];
      anyBed = true;
    }
  // Sum in id order: the slot order depends on the history of reorders, the id order does not.
  std::vector<std::size_t> byId(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    byId[k] = k;
  std::sort(byId.begin(), byId.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  for (std::size_t k : byId) {
    if (!p.isMobile(k))
      continue;
    ++mobile;
    ke += 0.5 * kMass * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]);
    kr += 0.5 * kInertia * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]);
    vx += p.vx[k];
    zsum += p.z[k] - o.bedTop;
  }
  if (mobile == 0)
    return o;
  const double nm = static_cast<double>(mobile);
  o.keTrans = ke / nm;
  o.keRot = kr / nm;
  o.meanVx = vx / nm;
  o.surface = o.bedTop + 2.0 * zsum / nm;
  const double zlo = o.bedTop + bulk.bottomMargin;
  const double zhi = o.surface - bulk.topMargin;
  if (zhi > zlo) {
    double vol = 0;
    for (std::size_t k : byId)
      if (p.isMobile(k))
        vol += sphereSlabVolume(p.z[k], zlo, zhi);
    o.phiBulk = vol / (sim.params().box.lx * sim.params().box.ly * (zhi - zlo));
  }
  const auto& t = sim.history().touching;
  for (double v : t)
    o.contacts += v > 0.0 ? 1 : 0;
  return o;
}

} // namespace chute
