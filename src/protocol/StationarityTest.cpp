// Trend fit over the last blocks of the KE and phi series, widening where they scatter.
#include "protocol/StationarityTest.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "analysis/TimeSeriesStatistics.hpp"

namespace chute {

Trend fitTrend(const std::vector<double>& y) {
  const LineFit f = fitLine(y);
  return {.slope = f.slope, .slopeError = f.slopeError};
}

void StationarityTest::add(double ke, double phi) {
  ke_.push_back(ke);
  phi_.push_back(phi);
}

void StationarityTest::reset() {
  ke_.clear();
  phi_.clear();
}

// A slow flow whose block means scatter by 10% of KE cannot pass over 10 blocks: the scatter
// alone puts the bound near 44%. A wider fit shrinks the slope's error as n^(-3/2), but only for
// uncorrelated blocks, and it dilutes a recent change of trend; so widening is opt-in, and stops
// at the first fit that shows a drift certainly above the allowance.
StationarityVerdict StationarityTest::verdict() const {
  if (ke_.size() < p_.blocks || p_.blocks < 2)
    return {};
  const std::size_t widest = std::min(std::max(p_.maxBlocks, p_.blocks), ke_.size());
  const auto shortfall = [&](const StationarityVerdict& v) {
    return std::max(p_.keDrift > 0 ? v.keBound / p_.keDrift : 0.0,
                    p_.phiDrift > 0 ? v.phiBound / p_.phiDrift : 0.0);
  };
  StationarityVerdict nearest;
  for (std::size_t n = p_.blocks;; n = std::min(2 * n, widest)) {
    bool drifting = false;
    StationarityVerdict v = over(n, drifting);
    if (v.steady)
      return v;
    if (nearest.window == 0 || shortfall(v) < shortfall(nearest))
      nearest = v;
    if (drifting || n == widest)
      return nearest;
  }
}

StationarityVerdict StationarityTest::over(std::size_t n, bool& drifting) const {
  StationarityVerdict v;
  v.window = n;
  const auto from = static_cast<std::ptrdiff_t>(ke_.size() - n);
  const std::vector<double> ke(ke_.begin() + from, ke_.end()), phi(phi_.begin() + from, phi_.end());
  double mean = 0;
  for (double k : ke)
    mean += k / static_cast<double>(ke.size());
  // A trend that is small but poorly known does not pass: what is held against the allowance is
  // the drift the average would see if the slope were at the far end of its confidence band.
  const Trend tk = fitTrend(ke), tp = fitTrend(phi);
  const double h = p_.horizonBlocks;
  const double scale = mean > 0 ? h / mean : 0.0;
  v.keTrend = tk.slope * scale;
  v.keBound = (std::fabs(tk.slope) + p_.sigmas * tk.slopeError) * scale;
  v.phiTrend = tp.slope * h;
  v.phiBound = (std::fabs(tp.slope) + p_.sigmas * tp.slopeError) * h;
  v.keScatter = p_.sigmas * tk.slopeError * scale;
  v.phiScatter = p_.sigmas * tp.slopeError * h;
  v.steady = mean > 0 && v.keBound < p_.keDrift && v.phiBound < p_.phiDrift;
  drifting = (std::fabs(tk.slope) - p_.sigmas * tk.slopeError) * scale > p_.keDrift ||
             (std::fabs(tp.slope) - p_.sigmas * tp.slopeError) * h > p_.phiDrift;
  return v;
}

void StationarityTest::restore(std::vector<double> ke, std::vector<double> phi) {
  if (ke.size() != phi.size())
    throw std::invalid_argument("stationarity series: KE and phi differ in length");
  ke_ = std::move(ke);
  phi_ = std::move(phi);
}

} // namespace chute
