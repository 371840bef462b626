// Step loop: half kick + drift, neighbour check, contact and external forces, half kick.
#include "sim/Simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "integrate/VelocityVerlet.hpp"
#include "model/Units.hpp"
#include "particles/HeapBytes.hpp"

namespace chute {

Simulation::Simulation(SimulationParams params, ParticleStore particles)
    : params_(params), law_(ContactLaw::from(params.contact, params.dt)),
      store_(std::move(particles)), cells_(params.cellOrder) {
  setTheta(params_.thetaDeg);
  floorZ_ = floorOf(store_);
  for (std::size_t k = 0; k < store_.size(); ++k)
    if (!store_.isMobile(k)) {
      store_.vx[k] = store_.vy[k] = store_.vz[k] = 0.0;
      store_.wx[k] = store_.wy[k] = store_.wz[k] = 0.0;
    }
  refresh();
}

Simulation::Simulation(SimulationParams params, SimulationState state)
    : params_(params), law_(ContactLaw::from(params.contact, params.dt)),
      store_(std::move(state.particles)), cells_(params.cellOrder), list_(std::move(state.list)),
      history_(std::move(state.history)), x0_(std::move(state.x0)), y0_(std::move(state.y0)),
      z0_(std::move(state.z0)), step_(state.step), rebuilds_(state.rebuilds) {
  setTheta(state.thetaDeg);
  floorZ_ = floorOf(store_);
  params_.globalDamping = state.globalDamping;
  // The order is a function of the pair set, so this gives back the exporting run's order.
  const std::vector<std::uint32_t> from = list_.arrangeInBlocks(store_.size());
  history_.reorder(from);
  // The cell list is rebuilt from scratch at the next rebuild and needs no restoring; the forces
  // of the last step came with the particles, each pair's with the state (stored here in list
  // order: position[k] = k).
  const std::size_t pairs = from.size();
  if (state.pairFx.size() == pairs) {
    pairForces_.resize(pairs);
    const AlignedVector<double>* saved[] = {&state.pairFx, &state.pairFy, &state.pairFz,
                                            &state.pairTx, &state.pairTy, &state.pairTz};
    AlignedVector<double>* into[] = {&pairForces_.fx, &pairForces_.fy, &pairForces_.fz,
                                     &pairForces_.tx, &pairForces_.ty, &pairForces_.tz};
    for (int c = 0; c < 6; ++c)
      for (std::size_t k = 0; k < pairs; ++k)
        (*into[c])[k] = (*saved[c])[from[k]];
    pairForces_.touchingPairs = 0;
    for (std::size_t k = 0; k < pairs; ++k) {
      pairForces_.position[k] = static_cast<std::uint32_t>(k);
      pairForces_.touchingPairs += history_.touching[k] != 0.0;
    }
  }
}

SimulationState Simulation::exportState() const {
  SimulationState s;
  s.particles = store_;
  s.list.i = list_.i;
  s.list.j = list_.j;
  s.history = history_;
  const std::size_t pairs = list_.i.size();
  if (pairForces_.position.size() == pairs) { // none before the first step
    AlignedVector<double>* into[] = {&s.pairFx, &s.pairFy, &s.pairFz,
                                     &s.pairTx, &s.pairTy, &s.pairTz};
    const AlignedVector<double>* from[] = {&pairForces_.fx, &pairForces_.fy, &pairForces_.fz,
                                           &pairForces_.tx, &pairForces_.ty, &pairForces_.tz};
    for (int c = 0; c < 6; ++c) {
      into[c]->assign(pairs, 0.0);
      for (std::size_t k = 0; k < pairs; ++k)
        if (history_.touching[k] != 0.0)
          (*into[c])[k] = (*from[c])[pairForces_.position[k]];
    }
  }
  s.x0 = x0_;
  s.y0 = y0_;
  s.z0 = z0_;
  s.step = step_;
  s.rebuilds = rebuilds_;
  s.thetaDeg = params_.thetaDeg;
  s.globalDamping = params_.globalDamping;
  return s;
}

double Simulation::floorOf(const ParticleStore& store) {
  // The bed never moves, so this is the same for a run and for its resumed continuation.
  constexpr double kNone = std::numeric_limits<double>::infinity();
  double lowest = kNone;
  for (std::size_t k = 0; k < store.size(); ++k)
    if (!store.isMobile(k))
      lowest = std::min(lowest, store.z[k]);
  return lowest == kNone ? -kNone : lowest;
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

std::size_t Simulation::bytes() const {
  return store_.bytes() + cells_.bytes() + list_.bytes() + history_.bytes() + pairForces_.bytes() +
         carry_.bytes() + heapBytes(x0_, y0_, z0_);
}

void Simulation::rebuild() {
  carry_.collect(list_, history_);
  // The rebuild count comes back with a checkpoint, so a resumed run reorders on the same steps.
  const bool reorder = rebuilds_ % std::max(1, params_.reorderEvery) == 0;
  if (reorder)
    cells_.sortAndBin(store_, params_.box, kDiameter + params_.skin);
  else
    cells_.bin(store_, params_.box, kDiameter + params_.skin);
  list_.build(store_, params_.box, cells_, kDiameter + params_.skin);
  carry_.apply(list_, reorder ? &cells_.order() : nullptr, history_);
  x0_ = store_.x;
  y0_ = store_.y;
  z0_ = store_.z;
  ++rebuilds_;
}

void Simulation::computeForces(const ContactLaw& law) {
  const ExternalForce external{
      .gx = gx_, .gz = gz_, .damping = params_.globalDamping, .floorZ = floorZ_, .law = law};
  computeContactForces(params_.kernel, law, store_, params_.box, list_, history_, pairForces_,
                       &external);
}

void Simulation::step() {
  // The drift measures in the same pass how far the spheres moved since the last rebuild, and
  // whether that may let the list miss a pair (driftNeedsRebuild: exact, the same decision for
  // any thread count).
  const DriftWatch watch{x0_.data(), y0_.data(), z0_.data(), 0.25 * params_.skin * params_.skin};
  if (verletFirstHalf(store_, params_.dt, watch))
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
