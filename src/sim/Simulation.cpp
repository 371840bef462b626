// Step loop: half kick + drift, neighbour check, contact forces and gravity, half kick.
#include "sim/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "integrate/VelocityVerlet.hpp"
#include "model/Units.hpp"

namespace chute {

Simulation::Simulation(SimulationParams params, ParticleStore particles)
    : params_(params), law_(ContactLaw::from(params.contact, params.dt)),
      store_(std::move(particles)) {
  setTheta(params_.thetaDeg);
  for (std::size_t k = 0; k < store_.size(); ++k)
    if (!store_.isMobile(k)) {
      store_.vx[k] = store_.vy[k] = store_.vz[k] = 0.0;
      store_.wx[k] = store_.wy[k] = store_.wz[k] = 0.0;
    }
  refresh();
}

Simulation::Simulation(SimulationParams params, SimulationState state)
    : params_(params), law_(ContactLaw::from(params.contact, params.dt)),
      store_(std::move(state.particles)), list_(std::move(state.list)),
      history_(std::move(state.history)), x0_(std::move(state.x0)), y0_(std::move(state.y0)),
      z0_(std::move(state.z0)), step_(state.step), rebuilds_(state.rebuilds) {
  setTheta(state.thetaDeg);
  params_.globalDamping = state.globalDamping;
  // The order is a function of the pair set, so this gives back the exporting run's order.
  const std::vector<std::uint32_t> from = list_.arrangeInBlocks(store_.size());
  history_.reorder(from);
  // The cell list is rebuilt from scratch at the next rebuild and needs no restoring; the forces
  // of the last step came with the particles.
}

SimulationState Simulation::exportState() const {
  SimulationState s;
  s.particles = store_;
  s.list.i = list_.i;
  s.list.j = list_.j;
  s.history = history_;
  s.x0 = x0_;
  s.y0 = y0_;
  s.z0 = z0_;
  s.step = step_;
  s.rebuilds = rebuilds_;
  s.thetaDeg = params_.thetaDeg;
  s.globalDamping = params_.globalDamping;
  return s;
}

void Simulation::setTheta(double thetaDeg) {
  params_.thetaDeg = thetaDeg;
  const double th = thetaDeg * kPi / 180.0;
  gx_ = params_.gravity * std::sin(th);
  gz_ = -params_.gravity * std::cos(th);
}

void Simulation::refresh() {
  rebuild();
  // Like LAMMPS's setup: forces of the current state without advancing the shear history.
  computeForces(law_.setupPass());
}

void Simulation::permute(const std::vector<std::uint32_t>& order) {
  std::vector<std::uint32_t> newSlot(order.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    newSlot[order[k]] = static_cast<std::uint32_t>(k);
  store_.permute(order);
  // The list is only read by the history carry from here on; it needs the new slots of its pairs.
  for (auto& a : list_.i)
    a = newSlot[a];
  for (auto& b : list_.j)
    b = newSlot[b];
  refresh();
}

bool Simulation::movedTooFar() const {
  const double lim2 = 0.25 * params_.skin * params_.skin;
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store_.size());
  int moved = 0;
  // A max-reduction of a flag: exact, so the decision is the same for every thread count.
#pragma omp parallel for reduction(max : moved) schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double dx = store_.x[k] - x0_[k], dy = store_.y[k] - y0_[k], dz = store_.z[k] - z0_[k];
    if (dx * dx + dy * dy + dz * dz > lim2)
      moved = 1;
  }
  return moved != 0;
}

void Simulation::rebuild() {
  carry_.collect(list_, history_, store_);
  // The rebuild count comes back with a checkpoint, so a resumed run reorders on the same steps.
  if (rebuilds_ % std::max(1, params_.reorderEvery) == 0)
    cells_.sortAndBin(store_, params_.box, kDiameter + params_.skin);
  else
    cells_.bin(store_, params_.box, kDiameter + params_.skin);
  list_.build(store_, params_.box, cells_, kDiameter + params_.skin);
  carry_.apply(list_, store_, history_);
  x0_ = store_.x;
  y0_ = store_.y;
  z0_ = store_.z;
  ++rebuilds_;
}

void Simulation::computeForces(const ContactLaw& law) {
  computeContactForces(law, store_, params_.box, list_, history_, pairForces_);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store_.size());
  const double gx = gx_, gz = gz_, damp = params_.globalDamping;
  ParticleStore& s = store_;
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double m = s.invMass[k] > 0.0 ? kMass : 0.0;
    s.fx[k] += m * (gx - damp * s.vx[k]);
    s.fy[k] += m * (-damp * s.vy[k]);
    s.fz[k] += m * (gz - damp * s.vz[k]);
    // The same drag rate on the spins, or a sphere can keep rolling down a groove of a pile
    // that should come to rest (paper footnote 5 relaxes to KE < 1e-8 m g d).
    const double rot = s.invMass[k] > 0.0 ? damp * kInertia : 0.0;
    s.tx[k] -= rot * s.wx[k];
    s.ty[k] -= rot * s.wy[k];
    s.tz[k] -= rot * s.wz[k];
  }
}

void Simulation::step() {
  verletFirstHalf(store_, params_.dt);
  if (movedTooFar())
    rebuild();
  computeForces(law_);
  verletSecondHalf(store_, params_.dt);
  ++step_;
}

void Simulation::run(std::int64_t steps) {
  for (std::int64_t s = 0; s < steps; ++s)
    step();
}

} // namespace chute
