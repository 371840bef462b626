// Copying a simulation state into a snapshot; the force split reads the pair force arrays only.
#include "sim/Snapshot.hpp"

#include <algorithm>
#include <numeric>

#include "model/Units.hpp"
#include "sim/Simulation.hpp"

namespace chute {

std::size_t Snapshot::mobileCount() const {
  return static_cast<std::size_t>(std::count(type.begin(), type.end(), ParticleType::Mobile));
}

void Snapshot::addParticle(std::int32_t pid, ParticleType t, double px, double py, double pz) {
  id.push_back(pid);
  type.push_back(t);
  x.push_back(box.foldX(px));
  y.push_back(box.foldY(py));
  z.push_back(pz);
  for (auto* c : {&vx, &vy, &vz, &wx, &wy, &wz})
    c->push_back(0.0);
}

void Snapshot::addContact(std::uint32_t a, std::uint32_t b, double fn, double ftx, double fty,
                          double ftz, bool plastic) {
  SnapshotContact c;
  c.a = a;
  c.b = b;
  c.bx = x[a] - x[b];
  c.by = y[a] - y[b];
  c.bx -= box.lx * std::nearbyint(c.bx / box.lx);
  c.by -= box.ly * std::nearbyint(c.by / box.ly);
  c.bz = z[a] - z[b];
  const double r = c.length();
  c.overlap = kDiameter - r;
  c.fnx = fn * c.bx / r;
  c.fny = fn * c.by / r;
  c.fnz = fn * c.bz / r;
  c.ftx = ftx;
  c.fty = fty;
  c.ftz = ftz;
  c.plastic = plastic;
  contacts.push_back(c);
}

Snapshot takeSnapshot(const Simulation& sim) {
  const ParticleStore& p = sim.particles();
  const PeriodicBox& box = sim.params().box;
  Snapshot s;
  s.step = sim.stepCount();
  s.time = sim.time();
  s.thetaDeg = sim.params().thetaDeg;
  s.gravity = sim.params().gravity;
  s.mu = sim.params().contact.mu;
  s.box = box;

  std::vector<std::uint32_t> byId(p.size());
  std::iota(byId.begin(), byId.end(), 0u);
  std::sort(byId.begin(), byId.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  std::vector<std::uint32_t> indexOfSlot(p.size());
  for (std::size_t k = 0; k < byId.size(); ++k) {
    const std::uint32_t slot = byId[k];
    indexOfSlot[slot] = static_cast<std::uint32_t>(k);
    s.id.push_back(p.id[slot]);
    s.type.push_back(p.type[slot]);
    s.x.push_back(box.foldX(p.x[slot]));
    s.y.push_back(box.foldY(p.y[slot]));
    s.z.push_back(p.z[slot]);
    s.vx.push_back(p.vx[slot]);
    s.vy.push_back(p.vy[slot]);
    s.vz.push_back(p.vz[slot]);
    s.wx.push_back(p.wx[slot]);
    s.wy.push_back(p.wy[slot]);
    s.wz.push_back(p.wz[slot]);
  }

  // Positions have not moved since the last force evaluation (the second half kick changes
  // velocities only), so the separation below is the one the kernel saw, computed the same way,
  // and "touching" is the kernel's own test rsq < d^2.
  const VerletList& list = sim.pairs();
  const PairForceArrays& f = sim.pairForces();
  const ContactHistory& h = sim.history();
  for (std::size_t k = 0; k < list.size() && k < f.fx.size(); ++k) {
    const std::uint32_t i = list.i[k], j = list.j[k];
    double dx = box.wrapDx(p.x[i] - p.x[j]);
    double dy = box.wrapDy(p.y[i] - p.y[j]);
    double dz = p.z[i] - p.z[j];
    const double rsq = dx * dx + dy * dy + dz * dz;
    if (!(rsq < kDiameter * kDiameter))
      continue;
    // The pair force is the force on slot i; orient everything from the smaller id.
    const double sign = p.id[i] < p.id[j] ? 1.0 : -1.0;
    SnapshotContact c;
    c.a = indexOfSlot[sign > 0 ? i : j];
    c.b = indexOfSlot[sign > 0 ? j : i];
    dx *= sign;
    dy *= sign;
    dz *= sign;
    const std::uint32_t e = f.position[k];
    const double fx = sign * f.fx[e], fy = sign * f.fy[e], fz = sign * f.fz[e];
    const double r = std::sqrt(rsq);
    const double nx = dx / r, ny = dy / r, nz = dz / r;
    const double fn = fx * nx + fy * ny + fz * nz;
    c.bx = dx;
    c.by = dy;
    c.bz = dz;
    c.fnx = fn * nx;
    c.fny = fn * ny;
    c.fnz = fn * nz;
    c.ftx = fx - c.fnx;
    c.fty = fy - c.fny;
    c.ftz = fz - c.fnz;
    c.overlap = kDiameter - r;
    c.plastic = h.plastic.size() > k && h.plastic[k] > 0.0;
    s.contacts.push_back(c);
  }
  std::sort(s.contacts.begin(), s.contacts.end(),
            [&](const auto& u, const auto& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
  return s;
}

} // namespace chute
