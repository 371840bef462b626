// When is a flow steady? A test on the time series of block means of KE and packing fraction:
// the linear trend across the last few blocks must be small against the mean (KE) or absolutely
// small (phi).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace chute {

struct StationarityParams {
  std::size_t blocks = 5;   // how many consecutive block means the trend is fitted over
  double keDrift = 0.05;    // allowed |trend| x span, relative to the mean KE
  double phiDrift = 0.003;  // allowed |trend| x span of phi, absolute
};

struct StationarityVerdict {
  bool steady = false;
  double keTrend = 0;  // relative change of KE across the fitted span
  double phiTrend = 0; // change of phi across the fitted span
};

class StationarityTest {
public:
  explicit StationarityTest(StationarityParams p = {}) : p_(p) {}
  void add(double keBlockMean, double phiBlockMean);
  void reset();
  StationarityVerdict verdict() const;
  std::size_t blocks() const { return ke_.size(); }

  // Exact text form for checkpoints (hex floats).
  std::string serialize() const;
  void deserialize(const std::string& text);

private:
  StationarityParams p_;
  std::vector<double> ke_, phi_;
};

// Least-squares slope of y against 0, 1, 2, ... (per block).
double trendPerBlock(const std::vector<double>& y);

} // namespace chute
