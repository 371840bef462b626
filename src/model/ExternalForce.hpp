// The forces on each sphere from outside its pair contacts: gravity on the tilted bed, the
// global viscous damping (paper footnote: added only once a flow has stopped), and the plate
// under the bed.
#pragma once

#include <limits>

#include "model/HertzHistoryForce.hpp"
#include "model/Units.hpp"

namespace chute {

struct ExternalForce {
  double gx = 0.0, gz = 0.0; // gravity along the flow and normal to the bed, g units
  double damping = 0.0;      // sqrt(g/d), drag rate on velocities and spins
  // The level the plate holds mobile centres above (Simulation::floorZ, the lowest bed centre),
  // with the contact law it acts by (plateForce); -inf: no plate.
  double floorZ = -std::numeric_limits<double>::infinity();
  ContactLaw law{};

  // Adds the force and torque on one sphere (nothing on a frozen one, invMass 0).
  [[gnu::always_inline]] void addTo(double invMass, double z, double vx, double vy, double vz,
                                    double wx, double wy, double wz, double& fx, double& fy,
                                    double& fz, double& tx, double& ty, double& tz) const {
    const double mobile = invMass > 0.0 ? 1.0 : 0.0;
    const double m = mobile * kMass;
    fx += m * (gx - damping * vx);
    fy += m * (-damping * vy);
    fz += m * (gz - damping * vz) + mobile * plateForce(law, floorZ - z, vz);
    // The same drag rate on the spins, or a sphere can keep rolling down a groove of a pile
    // that should come to rest (paper footnote 5 relaxes to KE < 1e-8 m g d).
    const double rot = invMass > 0.0 ? damping * kInertia : 0.0;
    tx -= rot * wx;
    ty -= rot * wy;
    tz -= rot * wz;
  }
};

} // namespace chute
