// Velocity-Verlet for translation and rotation of spheres, the scheme of LAMMPS fix nve/sphere.
#pragma once

#include "particles/ParticleStore.hpp"

namespace chute {

// Reference positions (those of the last list build) and half the skin, squared.
struct DriftWatch {
  const double *x0, *y0, *z0;
  double limit2;
};

// The displacements d_k of all spheres from their reference positions: the largest |d_k|^2, and
// the least and greatest of each component.
struct DriftSpread {
  double max2 = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
};

// Whether a list built with a skin, limit2 = (skin / 2)^2, may now miss a touching pair. A
// pair's separation has changed by |d_a - d_b| <= |d_a - c| + |d_b - c| for any one vector c, so
// the list is still complete while some c keeps every |d_k - c| within half the skin. c = 0 is
// the usual test (every sphere within half the skin of where it was; LAMMPS's `neigh_modify check
// yes`); c = the centre of the displacements' bounding box bounds |d_k - c| by half its
// diagonal. A flow down the incline carries every sphere downhill, from rest at the bed to the
// fastest at the surface, so the second about halves the first's rebuilds there; in a pile at
// rest the first is the tighter. Both are exact, so the decision is the same for any thread count.
inline bool driftNeedsRebuild(const DriftSpread& s, double limit2) {
  double spread2 = 0; // (half the bounding box's diagonal)^2
  for (int c = 0; c < 3; ++c)
    spread2 += 0.25 * (s.hi[c] - s.lo[c]) * (s.hi[c] - s.lo[c]);
  return s.max2 > limit2 && spread2 > limit2;
}

// Half kick of v and w, then drift of x. Frozen spheres (invMass 0) stay put without a branch.
// Returns whether the spheres' displacements from the references of watch may now let the list
// miss a pair (driftNeedsRebuild).
bool verletFirstHalf(ParticleStore& store, double dt, const DriftWatch& watch);
// The displacements of the spheres from the references of watch, measured.
DriftSpread driftSpread(const ParticleStore& store, const DriftWatch& watch);
// Second half kick with the forces of the new positions.
void verletSecondHalf(ParticleStore& store, double dt);

} // namespace chute
