// Statistical errors from block averages: per-configuration sums, pooled over contiguous blocks
// of configurations, give one estimate per block; their spread gives the error.
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace chute {

struct Estimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double error = std::numeric_limits<double>::quiet_NaN(); // NaN with fewer than two blocks
};

// sqrt(sum (x - mean)^2 / (n (n - 1))), the standard error of the mean of n independent
// estimates; centred (two passes), so that a spread far below the value, as of phi in a pile at
// rest, keeps the digits that a sum of squares would cancel away.
double standardErrorOfSpread(const std::vector<double>& v);

// Sums of the same channels, pooled over all configurations and over each block.
struct PooledSums {
  std::vector<double> all;
  std::vector<std::vector<double>> blocks;

  // f evaluated on the pooled sums of the whole series, and the standard error of the mean of
  // f over the blocks, sqrt(sum (f_b - mean)^2 / (B (B - 1))). Blocks where f is not finite
  // (empty bins) are left out. Estimating a ratio of sums from pooled sums (not a mean of
  // per-configuration ratios) weights every configuration by its content, as a long run would.
  template <class F> Estimate estimate(F&& f) const {
    Estimate e;
    e.value = f(std::span<const double>(all));
    std::vector<double> v;
    for (const auto& b : blocks) {
      const double x = f(std::span<const double>(b));
      if (std::isfinite(x))
        v.push_back(x);
    }
    if (v.size() >= 2)
      e.error = standardErrorOfSpread(v);
    return e;
  }
};

// The sums of the same channels over blocks of 1, 2, 4, ... consecutive configurations: the
// correlation-aware error of Flyvbjerg & Petersen's blocking (J. Chem. Phys. 91, 461 (1989)),
// for estimates that are functions of pooled sums.
struct BlockingSums {
  std::vector<double> all;
  std::vector<std::vector<std::vector<double>>> levels; // levels[j][b]: block b of 2^j frames
  std::size_t frames = 0;
  std::size_t minBlocks = 8;
  bool fixed = false; // errorSums(N > 0): one level, N blocks taken as independent

  // f on the pooled sums of the whole series, and its standard error: at each level, the
  // spread of f over the level's blocks (as PooledSums gives it; blocks where f is not finite
  // left out), among levels with at least minBlocks blocks; the level is the lowest that meets
  // Lee et al.'s rule (BlockingRule::MinimumError, analysis/TimeSeriesStatistics.hpp). Where none
  // does, the blocks are shorter than the correlation time (as for KE, correlated over tens of
  // tau, in a 200 tau window): the error is then the larger of the longest level's and
  // sqrt(s^2 g / N) of f on single configurations, g their statistical inefficiency, which
  // resolves correlations over up to about a tenth of the series. Fewer than two finite
  // configurations: NaN.
  template <class F> Estimate estimate(F&& f) const {
    Estimate e;
    e.value = f(std::span<const double>(all));
    std::vector<double> errors, single, v;
    for (std::size_t j = 0; j < levels.size(); ++j) {
      v.clear();
      for (const auto& b : levels[j]) {
        const double x = f(std::span<const double>(b));
        if (std::isfinite(x))
          v.push_back(x);
      }
      if (v.size() < 2 || (j > 0 && v.size() < minBlocks))
        break;
      errors.push_back(standardErrorOfSpread(v));
      if (j == 0)
        single = v;
    }
    if (!errors.empty())
      e.error = chooseError(errors, single);
    return e;
  }

private:
  double chooseError(const std::vector<double>& errors, const std::vector<double>& single) const;
};

// The per-configuration sums of a fixed number of channels, in time order.
class BlockAverage {
public:
  explicit BlockAverage(std::size_t channels = 0) : channels_(channels) {}
  std::size_t channels() const { return channels_; }
  std::size_t frames() const { return frames_; }
  // Appends one configuration; sums.size() must equal channels().
  void add(std::span<const double> sums);
  // Splits the configurations into min(blocks, frames) contiguous blocks of (nearly) equal
  // length. The blocks must be longer than the correlation time for the errors to hold; with
  // the default ten blocks a run of many correlation times is needed.
  PooledSums pooled(std::size_t blocks) const;
  // The blocking levels, down to the last with at least minBlocks blocks (an odd last block
  // of a level is left out of the next, as in Flyvbjerg & Petersen's pairwise averaging).
  BlockingSums blocking(std::size_t minBlocks = 8) const;
  // What the analysis estimates its errors from: blocking (fixedBlocks = 0, the default), or
  // a fixed number of blocks as one level (`chute analyze --blocks N`).
  BlockingSums errorSums(std::size_t fixedBlocks) const;
  // The whole state, for checkpoints (io/BinaryArchive).
  template <class Archive> void visit(Archive& a) {
    a(channels_);
    a(frames_);
    a(data_);
  }
  bool consistent() const { return data_.size() == frames_ * channels_; }

private:
  std::size_t channels_;
  std::size_t frames_ = 0;
  std::vector<double> data_; // frames x channels
};

} // namespace chute
