// The rough frozen bed: a layer cut from a dense random packing of the same spheres.
#pragma once

#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"
#include "setup/Random.hpp"

namespace chute {

struct RoughBedParams {
  double thickness = 1.2;       // d: spheres whose centres lie in a layer this thick are kept
  double packingFraction = 0.6; // of the random packing the layer is cut from
};

// Appends bed spheres (type Bed, ids from firstId) with centres in [0, thickness) in z.
// Returns the height of the highest bed centre.
double buildRoughBed(const RoughBedParams& p, const PeriodicBox& box, Random& rng,
                     ParticleStore& store, std::int32_t firstId);

} // namespace chute
