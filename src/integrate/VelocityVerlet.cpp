// Velocity-Verlet kicks and drift over the SoA columns.
#include "integrate/VelocityVerlet.hpp"

#include "model/Units.hpp"

namespace chute {

namespace {
// Drift = true also moves the spheres, in the same pass over the columns.
template <bool Drift>
void kick(ParticleStore& s, double dt) {
  const double dtf = 0.5 * dt;
  const double rot = dtf * kMass / kInertia; // invMass * m / I = 1/I for mobile, 0 for bed
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
  double *vx = s.vx.data(), *vy = s.vy.data(), *vz = s.vz.data();
  double *wx = s.wx.data(), *wy = s.wy.data(), *wz = s.wz.data();
  double *x = s.x.data(), *y = s.y.data(), *z = s.z.data();
  const double *fx = s.fx.data(), *fy = s.fy.data(), *fz = s.fz.data();
  const double *tx = s.tx.data(), *ty = s.ty.data(), *tz = s.tz.data();
  const double* im = s.invMass.data();
#pragma omp parallel for simd schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const double a = dtf * im[k];
    const double b = rot * im[k];
    vx[k] += a * fx[k];
    vy[k] += a * fy[k];
    vz[k] += a * fz[k];
    wx[k] += b * tx[k];
    wy[k] += b * ty[k];
    wz[k] += b * tz[k];
    if constexpr (Drift) {
      x[k] += dt * vx[k];
      y[k] += dt * vy[k];
      z[k] += dt * vz[k];
    }
  }
}
} // namespace

void verletFirstHalf(ParticleStore& s, double dt) { kick<true>(s, dt); }

void verletSecondHalf(ParticleStore& s, double dt) { kick<false>(s, dt); }

} // namespace chute
