// Velocity-Verlet kicks and drift over the SoA columns.
#include "integrate/VelocityVerlet.hpp"

#include "model/Units.hpp"

namespace chute {

namespace {
void kick(ParticleStore& s, double dt) {
  const double dtf = 0.5 * dt;
  const double rot = dtf * kMass / kInertia; // invMass * m / I = 1/I for mobile, 0 for bed
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double a = dtf * s.invMass[k];
    const double b = rot * s.invMass[k];
    s.vx[k] += a * s.fx[k];
    s.vy[k] += a * s.fy[k];
    s.vz[k] += a * s.fz[k];
    s.wx[k] += b * s.tx[k];
    s.wy[k] += b * s.ty[k];
    s.wz[k] += b * s.tz[k];
  }
}
} // namespace

void verletFirstHalf(ParticleStore& s, double dt) {
  kick(s, dt);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    s.x[k] += dt * s.vx[k];
    s.y[k] += dt * s.vy[k];
    s.z[k] += dt * s.vz[k];
  }
}

void verletSecondHalf(ParticleStore& s, double dt) { kick(s, dt); }

} // namespace chute
