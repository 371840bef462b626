// Velocity-Verlet kicks and drift over the SoA columns.
#include "integrate/VelocityVerlet.hpp"

#include <algorithm>
#include <atomic>

#include "model/Units.hpp"
#include "parallel/ThreadShare.hpp"

namespace chute {

namespace {
// Drift = true also moves the spheres, in the same pass over the columns, and returns whether
// one ended up further than watch allows from its reference position. Without Drift, watch is
// unused.
template <bool Drift> bool kick(ParticleStore& s, double dt, const DriftWatch* watch) {
  const double dtf = 0.5 * dt;
  const double rot = dtf * kMass / kInertia; // invMass * m / I = 1/I for mobile, 0 for bed
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
  double *vx = s.vx.data(), *vy = s.vy.data(), *vz = s.vz.data();
  double *wx = s.wx.data(), *wy = s.wy.data(), *wz = s.wz.data();
  double *x = s.x.data(), *y = s.y.data(), *z = s.z.data();
  const double *fx = s.fx.data(), *fy = s.fy.data(), *fz = s.fz.data();
  const double *tx = s.tx.data(), *ty = s.ty.data(), *tz = s.tz.data();
  const double* im = s.invMass.data();
  const double *x0 = Drift ? watch->x0 : nullptr, *y0 = Drift ? watch->y0 : nullptr,
               *z0 = Drift ? watch->z0 : nullptr;
  const double limit2 = Drift ? watch->limit2 : 0.0;
  // Any thread that finds a sphere too far raises the flag: the same decision for any thread
  // count.
  std::atomic<bool> movedFar{false};
#pragma omp parallel
  {
    const IndexRange share = threadShare(n);
    int moved = 0;
#pragma omp simd reduction(max : moved)
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k) {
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
        const double dx = x[k] - x0[k], dy = y[k] - y0[k], dz = z[k] - z0[k];
        moved = std::max(moved, dx * dx + dy * dy + dz * dz > limit2 ? 1 : 0);
      }
    }
    if (moved != 0)
      movedFar.store(true, std::memory_order_relaxed);
  }
  return movedFar.load(std::memory_order_relaxed);
}
} // namespace

bool verletFirstHalf(ParticleStore& s, double dt, const DriftWatch& watch) {
  return kick<true>(s, dt, &watch);
}

void verletSecondHalf(ParticleStore& s, double dt) {
  kick<false>(s, dt, nullptr);
}

} // namespace chute
