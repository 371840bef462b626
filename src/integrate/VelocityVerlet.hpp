// Velocity-Verlet for translation and rotation of spheres, the scheme of LAMMPS fix nve/sphere.
#pragma once

#include "particles/ParticleStore.hpp"

namespace chute {

// Reference positions and a squared distance: the drift reports whether any sphere ended up
// further than that from its reference position.
struct DriftWatch {
  const double *x0, *y0, *z0;
  double limit2;
};

// Half kick of v and w, then drift of x. Frozen spheres (invMass 0) stay put without a branch.
// Returns whether some sphere is now further than watch allows from its reference.
bool verletFirstHalf(ParticleStore& store, double dt, const DriftWatch& watch);
// Second half kick with the forces of the new positions.
void verletSecondHalf(ParticleStore& store, double dt);

} // namespace chute
