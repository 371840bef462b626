// The simulation domain: periodic in x (flow) and y (vorticity), open in z above the bed.
#pragma once

#include <cmath>

namespace chute {

struct PeriodicBox {
  double lx = 20.0;
  double ly = 10.0;

  // Nearest periodic image of a separation; valid while |d| < 1.5 L, which the skin guarantees.
  double wrapDx(double d) const { return d - lx * std::nearbyint(d / lx); }
  double wrapDy(double d) const { return d - ly * std::nearbyint(d / ly); }
  // Position folded into [0, L).
  double foldX(double v) const { return fold(v, lx); }
  double foldY(double v) const { return fold(v, ly); }

private:
  // A tiny negative v would round up to exactly L; keep the result strictly below L.
  static double fold(double v, double l) {
    const double f = v - l * std::floor(v / l);
    return f >= l ? f - l : f;
  }
};

} // namespace chute
