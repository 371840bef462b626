// The state of a run and its step loop: neighbours -> forces -> integrate.
#pragma once

#include <cstdint>

#include "kernels/ContactKernel.hpp"
#include "neighbours/CellList.hpp"
#include "neighbours/ContactHistory.hpp"
#include "neighbours/VerletList.hpp"
#include "particles/ParticleStore.hpp"
#include "sim/SimulationParams.hpp"

namespace chute {

// Everything a step depends on, in slot order: restoring it continues a run bit for bit.
struct SimulationState {
  ParticleStore particles; // including the forces of the last step
  VerletList list;         // pairs i, j (the per-particle indices are rebuilt)
  ContactHistory history;  // parallel to list
  // The force and torque on slot i of each pair of the list at the last step (0 where it did not
  // touch), parallel to list: what the analysis of a restored state reads before it steps.
  // Empty in a state from an older checkpoint.
  AlignedVector<double> pairFx, pairFy, pairFz, pairTx, pairTy, pairTz;
  AlignedVector<double> x0, y0, z0; // positions at the last rebuild
  std::int64_t step = 0;
  std::int64_t rebuilds = 0;
  double thetaDeg = 0;
  double globalDamping = 0;
};

class Simulation {
public:
  Simulation(SimulationParams params, ParticleStore particles);
  // Continues exactly from an exported state; params must be those of the exporting run except
  // tilt and global damping, which the state carries, unless refresh() follows at once (a list
  // for the new skin, forces of the new law; see startSimulation).
  Simulation(SimulationParams params, SimulationState state);
  SimulationState exportState() const;

  // One velocity-Verlet step; rebuilds the neighbour list when the spheres moved so far from
  // each other that it may miss a pair (driftNeedsRebuild).
  void step();
  void run(std::int64_t steps);
  // Change the tilt or the global damping without touching the state (used by protocols).
  void setTheta(double thetaDeg);
  void setGlobalDamping(double damping) { params_.globalDamping = damping; }

  const SimulationParams& params() const { return params_; }
  const ParticleStore& particles() const { return store_; }
  ParticleStore& mutableParticles() { return store_; }
  const VerletList& pairs() const { return list_; }
  const ContactHistory& history() const { return history_; }
  const PairForceArrays& pairForces() const { return pairForces_; }
  // Heap memory of the whole step loop: particles, cells, list, history, pair forces, scratch.
  std::size_t bytes() const;
  std::int64_t stepCount() const { return step_; }
  double time() const { return static_cast<double>(step_) * params_.dt; }
  std::int64_t rebuildCount() const { return rebuilds_; }
  // The plate under the bed pushes a mobile sphere whose centre is below this level back up, by
  // the contact law (plateForce, applied with the external forces).
  double floorZ() const { return floorZ_; }

  // Forces a rebuild now (after the state was edited from outside) and recomputes forces.
  // Edits may change values but not the slot order; reorder with permute().
  void refresh();
  // Moves slot order[k] to slot k (as a memory shuffle would) keeping every contact's history
  // attached to its particles, then refreshes.
  void permute(const std::vector<std::uint32_t>& order);

private:
  void rebuild();
  // The floor under the rough bed: the lowest bed centre (none without a bed).
  static double floorOf(const ParticleStore& store);
  void computeForces(const ContactLaw& law);

  SimulationParams params_;
  ContactLaw law_;
  double gx_ = 0, gz_ = 0;
  double floorZ_ = 0; // see floorOf
  ParticleStore store_;
  CellList cells_;
  VerletList list_;
  ContactHistory history_;
  PairForceArrays pairForces_;
  HistoryCarry carry_;
  AlignedVector<double> x0_, y0_, z0_; // positions at the last rebuild
  std::int64_t step_ = 0;
  std::int64_t rebuilds_ = 0;
};

} // namespace chute
