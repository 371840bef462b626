// Pooling per-configuration sums into blocks.
#include "analysis/BlockAverage.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "analysis/TimeSeriesStatistics.hpp"

namespace chute {

void BlockAverage::add(std::span<const double> sums) {
  if (sums.size() != channels_)
    throw std::logic_error("BlockAverage::add: wrong number of channels");
  data_.insert(data_.end(), sums.begin(), sums.end());
  ++frames_;
}

PooledSums BlockAverage::pooled(std::size_t blocks) const {
  PooledSums p;
  p.all.assign(channels_, 0.0);
  const std::size_t nb = std::min(blocks, frames_);
  p.blocks.assign(nb, std::vector<double>(channels_, 0.0));
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t lo = frames_ * b / nb, hi = frames_ * (b + 1) / nb;
    auto& out = p.blocks[b];
    for (std::size_t f = lo; f < hi; ++f)
      for (std::size_t c = 0; c < channels_; ++c)
        out[c] += data_[f * channels_ + c];
  }
  // Summing the block sums keeps the total independent of how the blocks were cut, up to
  // round-off; with no blocks (no frames) the totals stay zero.
  for (const auto& b : p.blocks)
    for (std::size_t c = 0; c < channels_; ++c)
      p.all[c] += b[c];
  return p;
}

double standardErrorOfSpread(const std::vector<double>& v) {
  const double nb = static_cast<double>(v.size());
  double m = 0, ss = 0;
  for (double x : v)
    m += x / nb;
  for (double x : v)
    ss += (x - m) * (x - m);
  return std::sqrt(ss / (nb * (nb - 1)));
}

BlockingSums BlockAverage::blocking(std::size_t minBlocks) const {
  BlockingSums s;
  s.frames = frames_;
  s.minBlocks = std::max<std::size_t>(minBlocks, 2);
  s.all.assign(channels_, 0.0);
  for (std::size_t f = 0; f < frames_; ++f)
    for (std::size_t c = 0; c < channels_; ++c)
      s.all[c] += data_[f * channels_ + c];
  if (frames_ == 0)
    return s;
  std::vector<std::vector<double>> level(frames_);
  for (std::size_t f = 0; f < frames_; ++f)
    level[f].assign(data_.begin() + static_cast<std::ptrdiff_t>(f * channels_),
                    data_.begin() + static_cast<std::ptrdiff_t>((f + 1) * channels_));
  for (;;) {
    const std::size_t n = level.size();
    s.levels.push_back(std::move(level));
    if (n / 2 < s.minBlocks)
      break;
    const auto& prev = s.levels.back();
    level.assign(n / 2, std::vector<double>(channels_, 0.0));
    for (std::size_t b = 0; b < n / 2; ++b)
      for (std::size_t c = 0; c < channels_; ++c)
        level[b][c] = prev[2 * b][c] + prev[2 * b + 1][c];
  }
  return s;
}

BlockingSums BlockAverage::errorSums(std::size_t fixedBlocks) const {
  if (fixedBlocks == 0)
    return blocking();
  PooledSums p = pooled(fixedBlocks);
  BlockingSums s;
  s.frames = frames_;
  s.minBlocks = 2;
  s.fixed = true;
  s.all = std::move(p.all);
  s.levels.push_back(std::move(p.blocks));
  return s;
}

double BlockingSums::chooseError(const std::vector<double>& errors,
                                 const std::vector<double>& single) const {
  if (fixed)
    return errors[0];
  // The rule counts the configurations where f is defined.
  if (const std::optional<std::size_t> j = minimumErrorLevel(errors, single.size()))
    return errors[*j];
  return std::max(errors.back(), meanWithError(single).error);
}

} // namespace chute
