// Synthetic series with a known truth for the statistics tests: normal draws that are the same
// with every standard library, and AR(1) noise.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

namespace chute::test {

// Normal draws by Box-Muller from mt19937_64, so that the draws (not only their rates) are the
// same with every standard library.
class Normal {
public:
  explicit Normal(std::uint64_t seed) : gen_(seed) {}
  double operator()() {
    if (has_) {
      has_ = false;
      return spare_;
    }
    const double u = uniform(), v = uniform();
    const double r = std::sqrt(-2 * std::log(u));
    spare_ = r * std::sin(2 * std::numbers::pi * v);
    has_ = true;
    return r * std::cos(2 * std::numbers::pi * v);
  }

private:
  double uniform() { return (static_cast<double>(gen_() >> 11) + 0.5) * 0x1.0p-53; }
  std::mt19937_64 gen_;
  bool has_ = false;
  double spare_ = 0;
};

// AR(1) with lag-1 autocorrelation rho and standard deviation sd, started in its stationary state.
inline std::vector<double> ar1(Normal& normal, std::size_t n, double rho, double sd,
                               double mean = 0) {
  std::vector<double> x(n);
  double v = sd * normal();
  const double kick = sd * std::sqrt(1 - rho * rho);
  for (double& e : x) {
    e = mean + v;
    v = rho * v + kick * normal();
  }
  return x;
}

// Exact variance of the mean of n consecutive AR(1) samples (variance sd^2):
// sd^2 / n [(1 + rho) / (1 - rho) - 2 rho (1 - rho^n) / (n (1 - rho)^2)].
inline double ar1MeanVariance(double rho, double sd, double n) {
  return sd * sd / n *
         ((1 + rho) / (1 - rho) - 2 * rho * (1 - std::pow(rho, n)) / (n * (1 - rho) * (1 - rho)));
}

} // namespace chute::test
