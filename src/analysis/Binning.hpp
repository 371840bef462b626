// Histogram bins on linear and logarithmic axes: index of a value and the edges of a bin.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace chute {

// count bins of equal width from lo; index() is -1 outside [lo, lo + count * width).
struct LinearBins {
  double lo = 0, width = 1;
  std::size_t count = 0;

  static LinearBins covering(double lo, double hi, double width) {
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil((hi - lo) / width - 1e-9)));
    return {lo, width, n};
  }
  long index(double v) const {
    const double u = (v - lo) / width;
    if (!(u >= 0.0) || u >= static_cast<double>(count))
      return -1;
    return static_cast<long>(u);
  }
  double lower(std::size_t i) const { return lo + width * static_cast<double>(i); }
  double upper(std::size_t i) const { return lo + width * static_cast<double>(i + 1); }
  double centre(std::size_t i) const { return lo + width * (static_cast<double>(i) + 0.5); }
  double hi() const { return upper(count - 1); }
};

// Bins of equal width in log10 between lo > 0 and hi; centre() is the geometric mean.
struct LogBins {
  double lo = 1e-4, hi = 1e2;
  std::size_t count = 0;

  static LogBins perDecade(double lo, double hi, std::size_t perDecade) {
    const double decades = std::log10(hi / lo);
    return {lo, hi,
            static_cast<std::size_t>(std::ceil(decades * static_cast<double>(perDecade) - 1e-9))};
  }
  long index(double v) const {
    if (!(v >= lo) || v >= hi)
      return -1;
    const auto i =
        static_cast<long>(static_cast<double>(count) * std::log10(v / lo) / std::log10(hi / lo));
    return i < static_cast<long>(count) ? i : static_cast<long>(count) - 1;
  }
  double lower(std::size_t i) const {
    return lo * std::pow(hi / lo, static_cast<double>(i) / static_cast<double>(count));
  }
  double upper(std::size_t i) const { return lower(i + 1); }
  double centre(std::size_t i) const { return std::sqrt(lower(i) * upper(i)); }
};

} // namespace chute
