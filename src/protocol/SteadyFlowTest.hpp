// When is a flow steady? Issue 32's test on the block means of KE and packing fraction: the end of
// the start-up transient by MSER, then the linear trend after it against an allowance, with
// autocorrelation-corrected errors. Stateless: it judges the whole series it is given.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "analysis/TimeSeriesStatistics.hpp"

namespace chute {

struct SteadyFlowParams {
  double horizonBlocks = 20; // blocks of the coming average, over which the drift is projected
  double keDrift = 0.05;     // tolerated drift of KE over the horizon, relative to its mean
  double phiDrift = 0.003;   // tolerated drift of phi over the horizon, absolute
  double sigmas = 2.0;       // the trend counts at |trend| + sigmas x its corrected error
  // The noise half of the allowance: a drift within this many correlation-corrected standard
  // errors of the coming average cannot be told from the average's own noise.
  double noiseSigmas = 2.0;
  std::size_t minBlocks = 40; // blocks after the transient, at least: twice the horizon
  std::size_t mserBatch = 1;  // MSER on the block means themselves (each already a batch mean)
  double maxTransientFraction = 0.5; // the transient is looked for in this first part only
  InefficiencyOptions acf;           // the window of the autocorrelation sums
};

// The judgement of one series over the steady part.
struct SeriesVerdict {
  double mean = 0;       // projected mean of the coming average, by the fitted line
  double trend = 0;      // drift over the horizon by the fitted slope (KE: relative to mean)
  double trendError = 0; // its standard error, corrected by g
  double bound = 0;      // |trend| + sigmas x trendError: what is held against the allowance
  double tolerance = 0;  // keDrift or phiDrift
  double noise = 0;      // noiseSigmas x the coming average's corrected standard error
  double allowance = 0;  // max(tolerance, noise)
  double g = 1;          // statistical inefficiency of the residuals about the line
  double gAverage = 1;   // g of a mean over the horizon, from the same correlation
  bool passes = false;   // bound < allowance
};

struct SteadyFlowVerdict {
  bool steady = false;
  std::size_t transientEnd = 0; // first block of the steady part (the later of KE's and phi's)
  std::size_t blocksUsed = 0;   // blocks after it, fitted
  SeriesVerdict ke, phi;
  std::string why; // one line: why not yet, or what passed
};

// Judges the block means so far (oldest first; the two series of equal length, else
// std::invalid_argument). Not steady with fewer than minBlocks after the transient.
SteadyFlowVerdict judgeSteadyFlow(std::span<const double> ke, std::span<const double> phi,
                                  const SteadyFlowParams& p = {});

} // namespace chute
