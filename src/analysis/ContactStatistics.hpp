// Contact statistics of the paper: coordination z_c, plastic fraction n_c, staticity index
// s_c = (3 - n_c) z_c / 2, P(zeta) of zeta = F_t / (mu F_n), and P(f) of f = F_n / <F_n>(z).
#pragma once

#include <vector>

#include "analysis/AnalysisParams.hpp"
#include "analysis/Binning.hpp"
#include "analysis/BlockAverage.hpp"
#include "analysis/PileGeometry.hpp"
#include "sim/Snapshot.hpp"

namespace chute {

// Contact numbers of one configuration. "Ends" count each contact once for every mobile sphere
// it touches, so z = ends / spheres. Bed spheres are never counted as spheres.
struct CoordinationCounts {
  double spheres = 0, ends = 0, endsNoBed = 0; // mobile spheres in the region
  double nonRattlers = 0, nonRattlerEnds = 0;  // after iterative rattler removal
};

// Counts for the mobile spheres whose centres lie in region (an infinite slab for all of them).
// Rattlers are found over the whole system, bed contacts included, before the region is cut.
CoordinationCounts countCoordination(const Snapshot& s, const Slab& region, int rattlerMaxContacts);

// f = |F_n| / <|F_n|> of each contact, the mean taken over the contacts of this configuration
// whose contact points (midpoints of the branch vectors) lie in the same slab
// [bedTop + k t, bedTop + (k+1) t). NaN for contacts in slabs with too few contacts.
std::vector<double> normalisedNormalForces(const Snapshot& s, double bedTop,
                                           const AnalysisParams& p);

struct ContactStatisticsResult {
  // Mobile spheres with centres in the bulk region; bed contacts counted, rattlers counted.
  Estimate zc;
  Estimate zcNoBed;                            // bulk, contacts with bed spheres not counted
  Estimate zcNoRattlers;                       // bulk, rattlers and their contacts removed
  Estimate zcAll, zcAllNoBed, zcAllNoRattlers; // the same over every mobile sphere
  Estimate rattlerFraction;                    // of all mobile spheres
  Estimate nc;              // contacts with contact point in the bulk at zeta >= 1 - tolerance
  Estimate ncFlag;          // the same from the contact law's own plastic flag
  Estimate ncAll;           // every contact
  Estimate sc;              // (3 - n_c) z_c / 2 with the bulk n_c and z_c
  Estimate scNoRattlers;    // (3 - n_c) z_c / 2 with z_c without rattlers
  Estimate meanZetaElastic; // mean zeta of the bulk contacts below the limit
  Estimate tensileFraction; // contacts whose normal force is attractive (damping), all contacts
  Estimate contactsPerFrame;
  double pfLeftOut = 0;       // fraction of contacts in slabs with too few contacts
  double pfOutsideLinear = 0; // fraction of P(f) contacts beyond the linear histogram
  double zetaAboveOne = 0;    // fraction of bulk contacts with zeta > 1 + tolerance (expect 0)

  LinearBins fLinear;
  LogBins fLog;
  LinearBins zeta;
  std::vector<Estimate> pfLinear, pfLog, pzeta; // probability densities
};

class ContactStatistics {
public:
  explicit ContactStatistics(const AnalysisParams& p);
  void add(const Snapshot& s, const PileGeometry& g);
  ContactStatisticsResult result() const;
  bool consistent() const { return series_.consistent(); }
  template <class Archive> void visit(Archive& a) {
    a(fLinear_);
    a(zeta_);
    a(fLog_);
    series_.visit(a);
  }

private:
  AnalysisParams p_;
  LinearBins fLinear_, zeta_;
  LogBins fLog_;
  BlockAverage series_;
};

} // namespace chute
