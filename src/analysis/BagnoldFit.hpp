// Least-squares fit of the Bagnold velocity profile u(h) = A (H^{3/2} - (H - h)^{3/2}).
#pragma once

#include <limits>
#include <vector>

namespace chute {

struct BagnoldFit {
  double a = std::numeric_limits<double>::quiet_NaN();   // sqrt(g d) / d^{3/2}
  double h = std::numeric_limits<double>::quiet_NaN();   // flowing depth H, d
  double rms = std::numeric_limits<double>::quiet_NaN(); // rms residual, sqrt(g d)
  std::size_t points = 0;
  // The best H is the largest one tried: the profile has no Bagnold curvature (a thin pile's
  // nearly linear profile, whose limit is H -> infinity), and H and A mean little.
  bool atScanLimit = false;
};

// Fits velocities u[k] at heights h[k] above the base. Above H the profile is taken as the
// plug value A H^{3/2}, so that any H can be tried. For each H the best A is linear; H is
// found by a scan over [0.25, 4] times the highest point, refined by golden sections.
// Fewer than three points, or no motion at all, give NaN.
BagnoldFit fitBagnold(const std::vector<double>& h, const std::vector<double>& u);

} // namespace chute
