// The state a run starts from: a built rough bed with a pile above it, a LAMMPS data file, or a
// chute checkpoint, whose exact state (contact history included) goes on under the run's settings.
#pragma once

#include <optional>

#include "config/RunConfig.hpp"
#include "particles/ParticleStore.hpp"
#include "sim/Simulation.hpp"

namespace chute {

struct InitialState {
  ParticleStore particles;              // built, or read from a data file
  std::optional<SimulationState> exact; // read from a checkpoint instead
  const ParticleStore& store() const { return exact ? exact->particles : particles; }
};

// For a built state, the box is the configured one; for a file, the file's box replaces it.
InitialState makeInitialState(RunConfig& config);

// The simulation of params from the initial state. From a checkpoint, the clock starts at 0, the
// tilt and global damping are params', and the list is rebuilt for params' skin with the contact
// history carried into it, so that the first forces are those of params' law on that history.
Simulation startSimulation(const SimulationParams& params, InitialState initial);

} // namespace chute
