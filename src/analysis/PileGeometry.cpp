// Bed top, surface and bulk slab, with the definitions of sim/Observables.cpp.
#include "analysis/PileGeometry.hpp"

#include <algorithm>

namespace chute {

PileGeometry pileGeometry(const Snapshot& s, const AnalysisParams& p) {
  PileGeometry g;
  bool anyBed = false;
  double zsum = 0;
  std::size_t mobile = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (!s.isMobile(k)) {
      g.bedTop = anyBed ? std::max(g.bedTop, s.z[k]) : s.z[k];
      anyBed = true;
    }
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.isMobile(k)) {
      zsum += s.z[k] - g.bedTop;
      ++mobile;
    }
  g.surface = mobile ? g.bedTop + 2.0 * zsum / static_cast<double>(mobile) : g.bedTop;
  g.bulk = p.fixedBulk ? *p.fixedBulk
                       : Slab{g.bedTop + p.bulk.bottomMargin, g.surface - p.bulk.topMargin};
  return g;
}

} // namespace chute
