// The one seeded random generator of a run, with distributions defined here so that a seed gives
// the same numbers on every platform (std:: distributions are implementation-defined).
#pragma once

#include <cstdint>
#include <random>

namespace chute {

class Random {
public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::mt19937_64& engine() { return engine_; }

private:
  std::mt19937_64 engine_;
};

} // namespace chute
