// The state a run starts from: a LAMMPS data file, or a built rough bed with a pile above it.
#pragma once

#include "config/RunConfig.hpp"
#include "particles/ParticleStore.hpp"

namespace chute {

// For a built state, the box is the configured one; for a data file, the file's box replaces it.
ParticleStore makeInitialState(RunConfig& config);

} // namespace chute
