// The pair correlation function g(r) of the mobile spheres in a horizontal slab, normalised by
// the exact part of each spherical shell that lies inside the slab, so that neither the bed nor
// the free surface nor the slab's own faces bias it.
#pragma once

#include <vector>

#include "analysis/AnalysisParams.hpp"
#include "analysis/Binning.hpp"
#include "analysis/BlockAverage.hpp"
#include "sim/Snapshot.hpp"

namespace chute {

// Volume of the spherical shell r1 <= |x - c| < r2 around a centre at height zc that lies
// between the planes zlo <= z < zhi (Archimedes: a zone of a sphere of radius r spanning a
// height h has area 2 pi r h, and h is piecewise linear in r).
double shellSlabVolume(double zc, double r1, double r2, double zlo, double zhi);

struct PairCorrelationResult {
  LinearBins r;
  std::vector<Estimate> g;
  double density = 0; // mean number density of the partner spheres, 1/d^3
  double rMax = 0;    // the range actually used (at most half the smaller box side)
};

// g(r) = sum_i n_i(r) / (rho sum_i V_i(r)): n_i counts the partners at distance [r, r + dr) of
// centre i, V_i is the volume of that shell inside the partner slab, rho = (N_p - 1) / V_slab
// (one sphere is the centre), so an ideal gas filling the slab gives exactly 1 in expectation.
// Centres are the mobile spheres in the centre slab; partners those in the slab widened by
// partnerMargin on both sides (0 in production: centres and partners both in the bulk).
class PairCorrelation {
public:
  PairCorrelation(const AnalysisParams& p, const PeriodicBox& box);
  void add(const Snapshot& s, const Slab& centres, double partnerMargin = 0.0);
  PairCorrelationResult result() const;
  const LinearBins& bins() const { return bins_; }
  bool consistent() const { return series_.consistent(); }
  template <class Archive> void visit(Archive& a) {
    // The block count is a setting of the run that reads the state, not of the one that wrote
    // it (a resumed run estimates every error as its settings say); the slot stays for the
    // format.
    std::size_t archivedBlocks = blocks_;
    a(archivedBlocks);
    a(bins_);
    series_.visit(a);
  }

private:
  std::size_t blocks_;
  LinearBins bins_;
  BlockAverage series_; // per bin: pair count, normalisation; then density, frames
};

} // namespace chute
