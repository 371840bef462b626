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
    if (v.size() >= 2) {
      // Centred (two passes): a spread far below the value, as of phi in a pile at rest, keeps
      // its digits, which the sum of squares would cancel away.
      const double nb = static_cast<double>(v.size());
      double m = 0, ss = 0;
      for (double x : v)
        m += x / nb;
      for (double x : v)
        ss += (x - m) * (x - m);
      e.error = std::sqrt(ss / (nb * (nb - 1)));
    }
    return e;
  }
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
