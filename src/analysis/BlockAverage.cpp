// Pooling per-configuration sums into blocks.
#include "analysis/BlockAverage.hpp"

#include <algorithm>
#include <stdexcept>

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

} // namespace chute
