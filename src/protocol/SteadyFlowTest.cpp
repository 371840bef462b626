// MSER truncation, then the correlation-corrected trend of KE and phi against the allowance.
#include "protocol/SteadyFlowTest.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace chute {

namespace {

// One series over its steady part y. relative: KE, whose trend, error and noise are taken
// relative to the projected mean of the coming average.
SeriesVerdict judgeSeries(std::span<const double> y, double tolerance, bool relative,
                          const SteadyFlowParams& p) {
  SeriesVerdict v;
  const double h = p.horizonBlocks;
  const double m = static_cast<double>(y.size());
  const LineFit f = fitLine(y);
  // The residuals, not the series: a trend must not widen its own allowance by looking like
  // slow noise.
  InefficiencyOptions o = p.acf;
  o.horizon = static_cast<std::size_t>(std::max(1.0, std::round(h)));
  const Inefficiency ineff = statisticalInefficiency(f.residuals, o);
  v.g = ineff.g;
  v.gAverage = ineff.gHorizon;
  double ss = 0;
  for (double r : f.residuals)
    ss += r * r;
  const double var = ss / std::max(1.0, m - 2);
  // The slope's error for correlated residuals: the ordinary one times sqrt(g). The slope is a
  // smooth weighted sum of the residuals, so their long-run variance sets it as for the mean.
  const double slopeError = f.slopeError * std::sqrt(v.g);
  const double averageError = std::sqrt(var * v.gAverage / h);
  // The coming average covers blocks m .. m + H - 1 of the line.
  v.mean = f.intercept + f.slope * (m + 0.5 * (h - 1));
  const double scale = relative ? (v.mean > 0 ? 1 / v.mean : 0.0) : 1.0;
  v.trend = f.slope * h * scale;
  v.trendError = slopeError * h * scale;
  v.bound = std::fabs(v.trend) + p.sigmas * v.trendError;
  v.tolerance = tolerance;
  v.noise = p.noiseSigmas * averageError * scale;
  v.allowance = std::max(v.tolerance, v.noise);
  v.passes = (!relative || v.mean > 0) && v.bound < v.allowance;
  return v;
}

std::string describe(const char* name, const SeriesVerdict& v, bool relative) {
  char buf[256];
  const double u = relative ? 100.0 : 1.0; // KE in percent, phi absolute
  const char* fmtRel = "%s trend %+.1f%% +- %.1f%% over the average: bound %.1f%% %s allowance "
                       "%.1f%% (tolerance %.1f%%, the average's noise %.1f%%, g %.1f)";
  const char* fmtAbs = "%s trend %+.4f +- %.4f over the average: bound %.4f %s allowance %.4f "
                       "(tolerance %.4f, the average's noise %.4f, g %.1f)";
  std::snprintf(buf, sizeof buf, relative ? fmtRel : fmtAbs, name, u * v.trend, u * v.trendError,
                u * v.bound, v.passes ? "within" : "above", u * v.allowance, u * v.tolerance,
                u * v.noise, v.g);
  return buf;
}

} // namespace

// The allowance has two halves. A drift below the tolerance is small enough to ignore. A drift
// below noiseSigmas standard errors of the coming average moves that average by at most one of
// its own standard errors from the values at the window's ends (a line's mean sits halfway), so
// it is inside the error bar the average will report and cannot be told from its noise there.
// The trend's error shrinks as the fitted blocks grow (as m^-3/2) while the allowance does not,
// so a flow in either half passes once enough blocks are in; one above both passes only when its
// fitted trend falls sigmas errors short of the truth.
SteadyFlowVerdict judgeSteadyFlow(std::span<const double> ke, std::span<const double> phi,
                                  const SteadyFlowParams& p) {
  if (ke.size() != phi.size())
    throw std::invalid_argument("steady-flow test: KE and phi series differ in length");
  SteadyFlowVerdict v;
  const std::size_t n = ke.size();
  // The steady part must be steady in both: the later of the two transients. It is looked for
  // where it leaves at least minBlocks after it.
  const std::size_t keep = std::max<std::size_t>(p.minBlocks, 3);
  const double fraction =
      n > keep
          ? std::min(p.maxTransientFraction, static_cast<double>(n - keep) / static_cast<double>(n))
          : 0.0;
  v.transientEnd = std::max(msertTruncation(ke, p.mserBatch, fraction),
                            msertTruncation(phi, p.mserBatch, fraction));
  v.blocksUsed = n - v.transientEnd;
  char buf[160];
  if (v.blocksUsed < keep) {
    std::snprintf(buf, sizeof buf,
                  "%zu blocks after the transient (which ends at block %zu), %zu "
                  "needed",
                  v.blocksUsed, v.transientEnd, std::max<std::size_t>(p.minBlocks, 3));
    v.why = buf;
    return v;
  }
  v.ke = judgeSeries(ke.subspan(v.transientEnd), p.keDrift, true, p);
  v.phi = judgeSeries(phi.subspan(v.transientEnd), p.phiDrift, false, p);
  v.steady = v.ke.passes && v.phi.passes;
  std::snprintf(buf, sizeof buf, "over blocks %zu-%zu: ", v.transientEnd, n - 1);
  v.why = buf;
  if (v.ke.mean <= 0)
    v.why += "KE's fitted line reaches zero within the average";
  else if (v.steady)
    v.why += "steady; " + describe("KE", v.ke, true) + "; " + describe("phi", v.phi, false);
  else if (!v.ke.passes && !v.phi.passes)
    v.why += describe("KE", v.ke, true) + "; " + describe("phi", v.phi, false);
  else
    v.why += v.ke.passes ? describe("phi", v.phi, false) : describe("KE", v.ke, true);
  return v;
}

} // namespace chute
