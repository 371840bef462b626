// Dense random packing by overlap relaxation between two flat walls, and the cut of the bed layer.
#include "setup/RoughBed.hpp"

#include <algorithm>
#include <cmath>

#include "model/Units.hpp"
#include "neighbours/CellList.hpp"
#include "neighbours/VerletList.hpp"

namespace chute {

double buildRoughBed(const RoughBedParams& p, const PeriodicBox& box, Random& rng,
                     ParticleStore& store, std::int32_t firstId) {
  // Centres fill a slab one diameter lower than the walls' distance, which sets the count.
  // The packing is made taller than the layer and the layer cut from its middle, away from the
  // walls, where the walls would have layered the spheres.
  const double height = p.thickness + 4.0;
  const auto count = static_cast<std::size_t>(
      std::llround(p.packingFraction * box.lx * box.ly * (height - kDiameter) / kSphereVolume));
  ParticleStore pack;
  pack.reserve(count);
  for (std::size_t k = 0; k < count; ++k)
    pack.add(static_cast<std::int32_t>(k), ParticleType::Mobile, rng.uniform(0.0, box.lx),
             rng.uniform(0.0, box.ly), rng.uniform(kRadius, height - kRadius));

  // Push overlapping pairs apart (half the overlap each, under-relaxed) until the largest
  // overlap is below 1% of d: a soft-sphere energy minimisation by steepest descent.
  CellList cells(CellOrder::Rows);
  VerletList list;
  std::vector<double> mx(count), my(count), mz(count);
  for (int iter = 0; iter < 5000; ++iter) {
    cells.sortAndBin(pack, box, kDiameter);
    list.build(pack, box, cells, kDiameter);
    std::fill(mx.begin(), mx.end(), 0.0);
    std::fill(my.begin(), my.end(), 0.0);
    std::fill(mz.begin(), mz.end(), 0.0);
    double worst = 0.0;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto a = list.i[k], b = list.j[k];
      const double dx = box.wrapDx(pack.x[a] - pack.x[b]);
      const double dy = box.wrapDy(pack.y[a] - pack.y[b]);
      const double dz = pack.z[a] - pack.z[b];
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double overlap = kDiameter - r;
      worst = std::max(worst, overlap);
      const double push = 0.3 * overlap / std::max(r, 1e-9);
      mx[a] += push * dx, my[a] += push * dy, mz[a] += push * dz;
      mx[b] -= push * dx, my[b] -= push * dy, mz[b] -= push * dz;
    }
    for (std::size_t k = 0; k < count; ++k) {
      pack.x[k] += mx[k];
      pack.y[k] += my[k];
      pack.z[k] = std::clamp(pack.z[k] + mz[k], kRadius, height - kRadius);
    }
    if (worst < 0.01 * kDiameter)
      break;
  }

  const double lo = 0.5 * (height - p.thickness);
  double top = 0.0;
  std::int32_t next = firstId;
  // Deterministic order: by the packing's own ids.
  std::vector<std::size_t> keep;
  for (std::size_t k = 0; k < count; ++k)
    if (pack.z[k] >= lo && pack.z[k] < lo + p.thickness)
      keep.push_back(k);
  std::sort(keep.begin(), keep.end(), [&](auto a, auto b) { return pack.id[a] < pack.id[b]; });
  for (std::size_t k : keep) {
    const double zc = pack.z[k] - lo;
    store.add(next++, ParticleType::Bed, box.foldX(pack.x[k]), box.foldY(pack.y[k]), zc);
    top = std::max(top, zc);
  }
  return top;
}

} // namespace chute
