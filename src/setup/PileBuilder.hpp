// The initial pile: mobile spheres on a jittered lattice above the bed, without overlaps.
#pragma once

#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"
#include "setup/Random.hpp"

namespace chute {

struct PileParams {
  std::int64_t count = 8000; // mobile spheres
  double spacing = 1.05;     // lattice spacing, d (> 1 + 2 jitter keeps them apart)
  double jitter = 0.02;      // uniform random offset of each coordinate, d
  double initialSpeed = 0.1; // scale of random initial velocities, sqrt(g d)
};

// Appends the mobile spheres (ids from firstId) in layers starting one diameter above bedTop.
void buildPile(const PileParams& p, const PeriodicBox& box, double bedTop, Random& rng,
               ParticleStore& store, std::int32_t firstId);

} // namespace chute
