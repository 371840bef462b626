// LAMMPS data files (atom_style sphere; type 1 mobile, type 2 frozen bed): chute's interchange
// format with LAMMPS, LIGGGHTS and OVITO.
#pragma once

#include <string>

#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

struct LammpsState {
  ParticleStore particles;
  PeriodicBox box;
};

// Throws std::runtime_error with a one-line message naming the file and line when the file is
// unreadable, malformed or describes something chute does not model (other diameters, masses):
// an atom count the file cannot hold (refused before anything is reserved), ids outside 1 to
// 2^31 - 1 or repeated, types other than 1 and 2, bounds with lo >= hi or a periodic side over
// 2^21 d, a missing 'zlo zhi', a non-finite number, a mobile sphere outside [zlo, zhi]. Periodic
// x and y outside the box are wrapped into [0, L), as LAMMPS does, up to 512 box lengths away.
LammpsState readLammpsData(const std::string& path);

// Positions, velocities and spins at full double precision (%.17g), ids as in the store.
// zlo/zhi bracket all spheres; written to path via a temporary file and rename.
void writeLammpsData(const std::string& path, const ParticleStore& store, const PeriodicBox& box);

} // namespace chute
