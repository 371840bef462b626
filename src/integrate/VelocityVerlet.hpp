// Velocity-Verlet for translation and rotation of spheres, the scheme of LAMMPS fix nve/sphere.
#pragma once

#include "particles/ParticleStore.hpp"

namespace chute {

// Half kick of v and w, then drift of x. Frozen spheres (invMass 0) stay put without a branch.
void verletFirstHalf(ParticleStore& store, double dt);
// Second half kick with the forces of the new positions.
void verletSecondHalf(ParticleStore& store, double dt);

} // namespace chute
