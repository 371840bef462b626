// The simulation domain: periodic in x (flow) and y (vorticity), open in z above the bed.
#pragma once

#include <cmath>

namespace chute {

struct PeriodicBox {
  double lx = 20.0;
  double ly = 10.0;

  // Nearest periodic image of a separation of two folded positions. Positions are folded at every
  // rebuild, and the separation of two spheres changes by less than a skin before the next
  // (driftNeedsRebuild), so |d| < L + skin < 1.5 L and one conditional shift suffices; written as
  // selects so that the pair loop vectorises.
  double wrapDx(double d) const { return wrap(d, lx); }
  double wrapDy(double d) const { return wrap(d, ly); }
  // Position folded into [0, L).
  double foldX(double v) const { return fold(v, lx); }
  double foldY(double v) const { return fold(v, ly); }

private:
  static double wrap(double d, double l) {
    const double half = 0.5 * l;
    return d > half ? d - l : (d < -half ? d + l : d);
  }
  // A tiny negative v would round up to exactly L; keep the result strictly below L.
  static double fold(double v, double l) {
    const double f = v - l * std::floor(v / l);
    return f >= l ? f - l : f;
  }
};

} // namespace chute
