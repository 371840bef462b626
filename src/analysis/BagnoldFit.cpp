// A one-parameter scan with the amplitude solved in closed form.
#include "analysis/BagnoldFit.hpp"

#include <algorithm>
#include <cmath>

namespace chute {

namespace {
double shape(double depth, double h) {
  return std::pow(depth, 1.5) - std::pow(std::max(depth - h, 0.0), 1.5);
}

// Residual sum of squares at depth H with the optimal amplitude, which it returns in a.
double residual(const std::vector<double>& h, const std::vector<double>& u, double depth,
                double& a) {
  double fu = 0, ff = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double f = shape(depth, h[k]);
    fu += f * u[k];
    ff += f * f;
  }
  a = ff > 0 ? fu / ff : 0.0;
  double r = 0;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double e = u[k] - a * shape(depth, h[k]);
    r += e * e;
  }
  return r;
}
} // namespace

BagnoldFit fitBagnold(const std::vector<double>& h, const std::vector<double>& u) {
  BagnoldFit fit;
  fit.points = h.size();
  if (h.size() < 3 || h.size() != u.size())
    return fit;
  const double top = *std::max_element(h.begin(), h.end());
  double umax = 0;
  for (double v : u)
    umax = std::max(umax, std::fabs(v));
  if (!(top > 0) || !(umax > 0))
    return fit;
  double a = 0, best = INFINITY, bestH = top;
  const int scan = 400;
  const double lo = 0.25 * top, hi = 4.0 * top;
  for (int k = 0; k <= scan; ++k) {
    const double depth = lo * std::pow(hi / lo, static_cast<double>(k) / scan);
    const double r = residual(h, u, depth, a);
    if (r < best) {
      best = r;
      bestH = depth;
    }
  }
  const double step = std::pow(hi / lo, 1.0 / scan);
  double x0 = bestH / step, x3 = bestH * step;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = x3 - g * (x3 - x0), x2 = x0 + g * (x3 - x0);
  double r1 = residual(h, u, x1, a), r2 = residual(h, u, x2, a);
  for (int it = 0; it < 100; ++it) {
    if (r1 < r2) {
      x3 = x2;
      x2 = x1;
      r2 = r1;
      x1 = x3 - g * (x3 - x0);
      r1 = residual(h, u, x1, a);
    } else {
      x0 = x1;
      x1 = x2;
      r1 = r2;
      x2 = x0 + g * (x3 - x0);
      r2 = residual(h, u, x2, a);
    }
  }
  fit.h = 0.5 * (x0 + x3);
  fit.atScanLimit = fit.h > hi / step;
  fit.rms = std::sqrt(residual(h, u, fit.h, fit.a) / static_cast<double>(h.size()));
  return fit;
}

} // namespace chute
