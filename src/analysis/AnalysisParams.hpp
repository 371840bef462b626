// The choices that define the analysed quantities (regions, bins, tolerances), with defaults.
#pragma once

#include <cstddef>
#include <optional>

#include "sim/Observables.hpp"

namespace chute {

// A horizontal slab zlo <= z < zhi, absolute heights in d.
struct Slab {
  double zlo = 0, zhi = 0;
  double thickness() const { return zhi - zlo; }
  bool contains(double z) const { return z >= zlo && z < zhi; }
};

struct AnalysisParams {
  // Bulk region: from bulk.bottomMargin above the bed top to bulk.topMargin below the free
  // surface (bed top + twice the mean height of the mobile spheres above it), re-measured in
  // every configuration: the same definition as phi_bulk in thermo.csv.
  BulkRegion bulk;
  // A fixed absolute slab instead, for hand-built configurations and tests.
  std::optional<Slab> fixedBulk;

  // Mean normal force <F_n>(z) is taken over the contacts whose contact point lies in the same
  // slab of this thickness, counted from the bed top, in each configuration separately. Slabs
  // with fewer contacts than minContactsPerSlab are left out of P(f).
  double forceSlab = 1.0;
  std::size_t minContactsPerSlab = 10;
  // P(f) histograms: linear bins on [0, fLinearMax), logarithmic bins on [fLogMin, fLogMax).
  double fLinearBin = 0.05;
  double fLinearMax = 8.0;
  double fLogMin = 1e-4;
  double fLogMax = 1e2;
  std::size_t fLogBinsPerDecade = 10;

  // A contact is plastic (at the Coulomb limit) when zeta = F_t / (mu F_n) >= 1 - this. The
  // contact law puts sliding contacts on the limit to round-off, and dumps keep 10 digits.
  double plasticTolerance = 1e-6;
  double zetaBin = 0.02; // P(zeta) on [0, 1]; the last bin includes zeta = 1
  // A mobile sphere with at most this many contacts is a rattler: with one contact or none it
  // cannot carry its weight. Removed iteratively with its contacts (O'Hern et al. 2003).
  int rattlerMaxContacts = 1;

  double profileBin = 0.5;     // d, height bins of the depth profiles, from 1 d below the bed top
  double bagnoldFitFrom = 1.0; // d above the bed top: below, the rough bed's slip layer

  double grBin = 0.01; // d: resolves the split second peak at sqrt(3) d and 2 d
  double grMax = 4.0;  // d, clipped to half the smaller box side

  double sqMax = 12.6; // 1/d, largest |q| component of S(q) (4 pi / d: two peaks)
  double sqBin = 0.1;  // 1/d, radial bins of S(|q|)
  int sqSpread = 6;    // half-width in grid points of the Gaussian spreading (~1e-6 error)

  // Statistical errors: 0, by blocking (BlockAverage::blocking, correlation-aware); N > 0, from
  // N contiguous time blocks taken as independent.
  std::size_t blocks = 0;
};

} // namespace chute
