// When is a flow steady? A test on the time series of block means of KE and packing fraction:
// the drift that the fitted linear trend predicts over the coming average, taken at the upper
// end of its confidence band, must be small against KE (relative) and for phi (absolute). Where
// the blocks scatter too much to bound it, the fit may widen over more of the series (opt-in).
#pragma once

#include <cstddef>
#include <vector>

namespace chute {

struct StationarityParams {
  std::size_t blocks = 10;   // consecutive block means the trend is fitted over (the last ones)
  std::size_t maxBlocks = 0; // the widest fit: blocks, twice as many, ... up to this (<= blocks:
                             // no widening)
  double horizonBlocks = 20; // blocks the drift is projected over (the protocol: its average)
  double keDrift = 0.05;     // allowed drift of KE over the horizon, relative to the mean KE
  double phiDrift = 0.003;   // allowed drift of phi over the horizon, absolute
  double sigmas = 2.0;       // the trend counts at |slope| + sigmas x its standard error
};

struct StationarityVerdict {
  bool steady = false;
  double keTrend = 0;  // relative change of KE over the horizon by the fitted slope
  double phiTrend = 0; // change of phi over the horizon by the fitted slope
  double keBound = 0;  // |keTrend| plus sigmas standard errors: what is held against keDrift
  double phiBound = 0; // the same for phi against phiDrift
  // The part of each bound that is the slope's error alone (sigmas of it): at or above the
  // allowance, the blocks scatter too much for this fit to pass even a flow with no trend.
  double keScatter = 0, phiScatter = 0;
  std::size_t window = 0; // the blocks fitted: the passing fit, else the one nearest to passing
};

class StationarityTest {
public:
  explicit StationarityTest(StationarityParams p = {}) : p_(p) {}
  void add(double keBlockMean, double phiBlockMean);
  void reset();
  StationarityVerdict verdict() const;
  std::size_t blocks() const { return ke_.size(); }

  // The block means so far (a checkpoint keeps them), and a series put back from one; throws
  // std::invalid_argument when the two differ in length.
  const std::vector<double>& keMeans() const { return ke_; }
  const std::vector<double>& phiMeans() const { return phi_; }
  void restore(std::vector<double> ke, std::vector<double> phi);

private:
  // The test over the last n blocks; drifting says whether the drift is above the allowance even
  // at the lower end of its confidence band.
  StationarityVerdict over(std::size_t n, bool& drifting) const;

  StationarityParams p_;
  std::vector<double> ke_, phi_;
};

// Least-squares line through (0, y0), (1, y1), ...: its slope per block and the standard error of
// that slope from the scatter about the line (zero for fewer than three points, where there is
// no scatter to estimate it from): fitLine's (analysis/TimeSeriesStatistics.hpp) slope and error.
struct Trend {
  double slope = 0, slopeError = 0;
};
Trend fitTrend(const std::vector<double>& y);

} // namespace chute
