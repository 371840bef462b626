// Gravity on the tilted bed and the global viscous damping of the mobile spheres (paper
// footnote: damping added only once a flow has stopped), per sphere.
#pragma once

#include "model/Units.hpp"

namespace chute {

struct BodyForce {
  double gx = 0.0, gz = 0.0; // gravity along the flow and normal to the bed, g units
  double damping = 0.0;      // sqrt(g/d), drag rate on velocities and spins

  // Adds the body force and torque on one sphere (nothing on a frozen one, invMass 0).
  [[gnu::always_inline]] void addTo(double invMass, double vx, double vy, double vz, double wx,
                                    double wy, double wz, double& fx, double& fy, double& fz,
                                    double& tx, double& ty, double& tz) const {
    const double m = invMass > 0.0 ? kMass : 0.0;
    fx += m * (gx - damping * vx);
    fy += m * (-damping * vy);
    fz += m * (gz - damping * vz);
    // The same drag rate on the spins, or a sphere can keep rolling down a groove of a pile
    // that should come to rest (paper footnote 5 relaxes to KE < 1e-8 m g d).
    const double rot = invMass > 0.0 ? damping * kInertia : 0.0;
    tx -= rot * wx;
    ty -= rot * wy;
    tz -= rot * wz;
  }
};

} // namespace chute
