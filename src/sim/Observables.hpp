// Cheap whole-system measurements for the thermo output and run decisions (KE, phi, flow speed).
// Computed serially in slot-independent order so that they are identical for any thread count.
#pragma once

#include <cstdint>

#include "sim/Simulation.hpp"

namespace chute {

struct BulkRegion {
  double bottomMargin = 4.0; // d above the bed top
  double topMargin = 4.0;    // d below the free surface
};

struct Observables {
  double keTrans = 0; // translational kinetic energy per mobile sphere, m g d
  double keRot = 0;   // rotational kinetic energy per mobile sphere, m g d
  double meanVx = 0;  // mean flow velocity of mobile spheres, sqrt(g d)
  double bedTop = 0;  // highest bed-sphere centre, d
  double surface = 0; // free-surface height: bed top + twice the mean height of mobile spheres
  double phiBulk = 0; // packing fraction of the bulk region (sphere volume cut exactly)
  std::int64_t contacts = 0; // touching pairs
};

Observables measure(const Simulation& sim, const BulkRegion& bulk);

// Volume of a sphere of diameter d centred at zc that lies between the planes zlo < zhi.
double sphereSlabVolume(double zc, double zlo, double zhi);

} // namespace chute
