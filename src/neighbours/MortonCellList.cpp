// Morton-ordered cell binning of the particle store.
#include "neighbours/MortonCellList.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace chute {

namespace {
// Spreads the low 21 bits of v so that two zero bits separate each original bit.
std::uint64_t spreadBits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
} // namespace

std::uint64_t MortonCellList::mortonCode(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz) {
  return spreadBits(cx) | spreadBits(cy) << 1 | spreadBits(cz) << 2;
}

void MortonCellList::cellOf(double x, double y, double z, int& cx, int& cy, int& cz) const {
  cx = std::min(nx_ - 1, static_cast<int>(x / wx_));
  cy = std::min(ny_ - 1, static_cast<int>(y / wy_));
  cz = std::clamp(static_cast<int>((z - zlo_) / wz_), 0, nz_ - 1);
}

void MortonCellList::setGeometry(ParticleStore& store, const PeriodicBox& box, double minCell) {
  const std::size_t n = store.size();
  nx_ = static_cast<int>(std::floor(box.lx / minCell));
  ny_ = static_cast<int>(std::floor(box.ly / minCell));
  // The 27-cell stencil with periodic wrap visits each cell once only with 3 or more cells.
  if (nx_ < 3 || ny_ < 3)
    throw std::invalid_argument(fmt::format(
        "box {} x {} d is too small: lx and ly must each be at least 3 neighbour cells ({} d)",
        box.lx, box.ly, 3 * minCell));
  wx_ = box.lx / nx_;
  wy_ = box.ly / ny_;
  wz_ = minCell;

  double zmin = 0.0, zmax = 0.0;
  if (n > 0) {
    auto [lo, hi] = std::minmax_element(store.z.begin(), store.z.end());
    zmin = *lo;
    zmax = *hi;
  }
  if (!std::isfinite(zmin) || !std::isfinite(zmax))
    throw std::runtime_error("simulation blew up: a particle position is not finite");
  zlo_ = zmin;
  const double height = zmax - zmin;
  if (height / wz_ > 1.0e7)
    throw std::runtime_error(
        fmt::format("simulation blew up: particles span {:.3g} d in z", height));
  nz_ = static_cast<int>(height / wz_) + 1;
  for (std::size_t k = 0; k < n; ++k) {
    store.x[k] = box.foldX(store.x[k]);
    store.y[k] = box.foldY(store.y[k]);
  }
}

void MortonCellList::bin(ParticleStore& store, const PeriodicBox& box, double minCell) {
  setGeometry(store, box, minCell);
  const std::size_t n = store.size();
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  std::vector<std::uint32_t> cellOfSlot(n);
  count_.assign(cells, 0);
  for (std::size_t k = 0; k < n; ++k) {
    int cx, cy, cz;
    cellOf(store.x[k], store.y[k], store.z[k], cx, cy, cz);
    cellOfSlot[k] = static_cast<std::uint32_t>(linear(cx, cy, cz));
    ++count_[cellOfSlot[k]];
  }
  first_.assign(cells, 0);
  for (std::size_t c = 1; c < cells; ++c)
    first_[c] = first_[c - 1] + count_[c - 1];
  std::vector<std::uint32_t> fill(first_);
  slots_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    slots_[fill[cellOfSlot[k]]++] = static_cast<std::uint32_t>(k);
}

void MortonCellList::sortAndBin(ParticleStore& store, const PeriodicBox& box, double minCell) {
  setGeometry(store, box, minCell);
  const std::size_t n = store.size();
  // Sorted by (Morton code of the cell, id): ties broken by the persistent id, so the order
  // never depends on the previous slot order. The id (order-preserving as unsigned) and the
  // slot ride in the second word, so the sort moves plain pairs.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> key(n);
  std::vector<std::uint32_t> cellOfSlot(n);
  for (std::size_t k = 0; k < n; ++k) {
    int cx, cy, cz;
    cellOf(store.x[k], store.y[k], store.z[k], cx, cy, cz);
    cellOfSlot[k] = static_cast<std::uint32_t>(linear(cx, cy, cz));
    const std::uint64_t id = static_cast<std::uint32_t>(store.id[k]) ^ 0x80000000u;
    key[k] = {mortonCode(static_cast<std::uint32_t>(cx), static_cast<std::uint32_t>(cy),
                         static_cast<std::uint32_t>(cz)),
              id << 32 | k};
  }
  std::sort(key.begin(), key.end());
  order_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    order_[k] = static_cast<std::uint32_t>(key[k].second & 0xffffffffu);
  store.permute(order_);

  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  first_.assign(cells, 0);
  count_.assign(cells, 0);
  for (std::size_t k = n; k-- > 0;) {
    const std::size_t c = cellOfSlot[order_[k]];
    first_[c] = static_cast<std::uint32_t>(k);
    ++count_[c];
  }
  slots_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    slots_[k] = static_cast<std::uint32_t>(k);
}

} // namespace chute
