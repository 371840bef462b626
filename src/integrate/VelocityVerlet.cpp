// Velocity-Verlet kicks and drift over the SoA columns.
#include "integrate/VelocityVerlet.hpp"

#include <algorithm>
#include <limits>

#include "model/Units.hpp"
#include "parallel/ThreadShare.hpp"

namespace chute {

namespace {
struct Columns {
  double *vx, *vy, *vz, *wx, *wy, *wz, *x, *y, *z;
  const double *fx, *fy, *fz, *tx, *ty, *tz, *im;
  explicit Columns(ParticleStore& s)
      : vx(s.vx.data()), vy(s.vy.data()), vz(s.vz.data()), wx(s.wx.data()), wy(s.wy.data()),
        wz(s.wz.data()), x(s.x.data()), y(s.y.data()), z(s.z.data()), fx(s.fx.data()),
        fy(s.fy.data()), fz(s.fz.data()), tx(s.tx.data()), ty(s.ty.data()), tz(s.tz.data()),
        im(s.invMass.data()) {}
};

// The half kick of sphere k: v += f dt / 2m, w += t dt / 2I (invMass * m / I = 1/I for mobile
// spheres, 0 for the bed).
[[gnu::always_inline]] inline void halfKick(const Columns& c, std::ptrdiff_t k, double dt) {
  const double a = 0.5 * dt * c.im[k], b = (0.5 * dt * kMass / kInertia) * c.im[k];
  c.vx[k] += a * c.fx[k];
  c.vy[k] += a * c.fy[k];
  c.vz[k] += a * c.fz[k];
  c.wx[k] += b * c.tx[k];
  c.wy[k] += b * c.ty[k];
  c.wz[k] += b * c.tz[k];
}
} // namespace

bool verletFirstHalf(ParticleStore& s, double dt, const DriftWatch& watch) {
  const Columns c(s);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
  const double *x0 = watch.x0, *y0 = watch.y0, *z0 = watch.z0;
  const double limit2 = watch.limit2;
  // Whether some sphere moved further than half the skin (a max-reduction of a flag: exact, and
  // unlike a floating-point minimum it vectorises). Only then is the spread measured.
  int moved = 0;
#pragma omp parallel reduction(max : moved)
  {
    const IndexRange share = threadShare(n);
#pragma omp simd reduction(max : moved)
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k) {
      halfKick(c, k, dt);
      c.x[k] += dt * c.vx[k];
      c.y[k] += dt * c.vy[k];
      c.z[k] += dt * c.vz[k];
      const double dx = c.x[k] - x0[k], dy = c.y[k] - y0[k], dz = c.z[k] - z0[k];
      moved = std::max(moved, dx * dx + dy * dy + dz * dz > limit2 ? 1 : 0);
    }
  }
  return moved != 0 && driftNeedsRebuild(driftSpread(s, watch), limit2);
}

DriftSpread driftSpread(const ParticleStore& s, const DriftWatch& watch) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
  const double *x = s.x.data(), *y = s.y.data(), *z = s.z.data();
  const double *x0 = watch.x0, *y0 = watch.y0, *z0 = watch.z0;
  // Minima and maxima are exact, so the spread is the same for any thread count. An empty store
  // keeps the zeros.
  constexpr double kBig = std::numeric_limits<double>::infinity();
  double max2 = 0, lox = n > 0 ? kBig : 0, loy = lox, loz = lox, hix = -lox, hiy = hix, hiz = hix;
#pragma omp parallel reduction(max : max2, hix, hiy, hiz) reduction(min : lox, loy, loz)
  {
    const IndexRange share = threadShare(n);
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k) {
      const double dx = x[k] - x0[k], dy = y[k] - y0[k], dz = z[k] - z0[k];
      max2 = std::max(max2, dx * dx + dy * dy + dz * dz);
      lox = std::min(lox, dx), loy = std::min(loy, dy), loz = std::min(loz, dz);
      hix = std::max(hix, dx), hiy = std::max(hiy, dy), hiz = std::max(hiz, dz);
    }
  }
  return {max2, {lox, loy, loz}, {hix, hiy, hiz}};
}

void verletSecondHalf(ParticleStore& s, double dt) {
  const Columns c(s);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(s.size());
#pragma omp parallel
  {
    const IndexRange share = threadShare(n);
#pragma omp simd
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
      halfKick(c, k, dt);
  }
}

} // namespace chute
