// Where the pile is in one configuration: bed top, free surface and the bulk slab between them.
#pragma once

#include "analysis/AnalysisParams.hpp"
#include "sim/Snapshot.hpp"

namespace chute {

struct PileGeometry {
  double bedTop = 0;  // highest bed-sphere centre (0 without a bed, as in thermo.csv)
  double surface = 0; // bed top + twice the mean height of the mobile spheres above it
  Slab bulk;          // the bulk region (may be empty, zhi <= zlo, for a thin pile)
};

PileGeometry pileGeometry(const Snapshot& s, const AnalysisParams& p);

} // namespace chute
