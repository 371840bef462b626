// Lattice placement of the mobile spheres that then settle under gravity.
#include "setup/PileBuilder.hpp"

#include <cmath>
#include <stdexcept>

#include "model/Units.hpp"

namespace chute {

void buildPile(const PileParams& p, const PeriodicBox& box, double bedTop, Random& rng,
               ParticleStore& store, std::int32_t firstId) {
  const int nx = static_cast<int>(std::floor(box.lx / p.spacing));
  const int ny = static_cast<int>(std::floor(box.ly / p.spacing));
  if (nx < 1 || ny < 1)
    throw std::invalid_argument("box is narrower than one lattice spacing of the initial pile");
  // Fill the full width: the lattice spacing is stretched to divide the box evenly.
  const double ax = box.lx / nx, ay = box.ly / ny;
  const double z0 = bedTop + kDiameter + p.jitter + 0.01;
  std::int32_t next = firstId;
  for (std::int64_t k = 0; k < p.count; ++k) {
    const std::int64_t layer = k / (nx * ny);
    const std::int64_t inLayer = k % (nx * ny);
    const double x =
        (static_cast<double>(inLayer % nx) + 0.5) * ax + rng.uniform(-p.jitter, p.jitter);
    const double y =
        (static_cast<double>(inLayer / nx) + 0.5) * ay + rng.uniform(-p.jitter, p.jitter);
    const double z = z0 + static_cast<double>(layer) * p.spacing + rng.uniform(-p.jitter, p.jitter);
    store.add(next++, ParticleType::Mobile, box.foldX(x), box.foldY(y), z);
    const std::size_t s = store.size() - 1;
    store.vx[s] = p.initialSpeed * rng.uniform(-1.0, 1.0);
    store.vy[s] = p.initialSpeed * rng.uniform(-1.0, 1.0);
    store.vz[s] = p.initialSpeed * rng.uniform(-1.0, 1.0);
  }
}

} // namespace chute
