// Cell binning of the particle store, sorted row by row or along the Morton curve.
#include "neighbours/CellList.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <fmt/format.h>
#include <omp.h>

#include "parallel/ThreadShare.hpp"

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

std::uint64_t CellList::mortonCode(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz) {
  return spreadBits(cx) | spreadBits(cy) << 1 | spreadBits(cz) << 2;
}

void CellList::cellOf(double x, double y, double z, int& cx, int& cy, int& cz) const {
  cx = std::min(nx_ - 1, static_cast<int>(x / wx_));
  cy = std::min(ny_ - 1, static_cast<int>(y / wy_));
  cz = std::clamp(static_cast<int>((z - zlo_) / wz_), 0, nz_ - 1);
}

void CellList::setGeometry(ParticleStore& store, const PeriodicBox& box, double minCell) {
  const std::size_t n = store.size();
  nx_ = cellsAcross(box.lx, minCell);
  ny_ = cellsAcross(box.ly, minCell);
  if (nx_ < kMinCellsAcross || ny_ < kMinCellsAcross)
    throw std::invalid_argument(fmt::format(
        "box {} x {} d is too small: lx and ly must each be at least {} neighbour cells ({} d)",
        box.lx, box.ly, kMinCellsAcross, kMinCellsAcross * minCell));
  wx_ = box.lx / nx_;
  wy_ = box.ly / ny_;
  wz_ = minCell;

  // Extent in z and folding in x and y in one parallel pass; a non-finite coordinate anywhere
  // is a blow-up (min and max alone would pass over a NaN).
  double zmin = n > 0 ? store.z[0] : 0.0, zmax = zmin;
  bool finite = true;
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel reduction(min : zmin) reduction(max : zmax) reduction(&& : finite)
  {
    const IndexRange share = threadShare(count);
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k) {
      const double z = store.z[k];
      finite = finite && std::isfinite(z) && std::isfinite(store.x[k]) && std::isfinite(store.y[k]);
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
      store.x[k] = box.foldX(store.x[k]);
      store.y[k] = box.foldY(store.y[k]);
    }
  }
  if (!finite || !std::isfinite(zmin) || !std::isfinite(zmax))
    throw std::runtime_error("simulation blew up: a particle position is not finite");
  zlo_ = zmin;
  const double height = zmax - zmin;
  // Morton codes hold 21 bits per direction, and the cell tables grow with the span: a pile
  // needing more than 2e6 layers of cells, or 64 cells per sphere, has blown apart.
  const double layers = height / wz_;
  if (layers > 2.0e6 || layers * nx_ * ny_ > 64.0 * static_cast<double>(n) + 1048576.0)
    throw std::runtime_error(
        fmt::format("simulation blew up: particles span {:.3g} d in z", height));
  nz_ = static_cast<int>(layers) + 1;
}

void CellList::rankCells() {
  // The table covers some rows of cells above the pile's present top, so that the pile's
  // surface moving up and down does not redo it at every rebuild (it is redone when the pile
  // needs less than half of it, so one sphere thrown high does not leave it large).
  rankNx_ = nx_;
  rankNy_ = ny_;
  rankNz_ = nz_ + nz_ / 4 + 1;
  const std::size_t cells = static_cast<std::size_t>(rankNx_) * rankNy_ * rankNz_;
  rank_.resize(cells);
  if (cellOrder_ == CellOrder::Rows) { // row-major: the rank is the index
    std::iota(rank_.begin(), rank_.end(), 0u);
    return;
  }
  std::vector<std::pair<std::uint64_t, std::uint32_t>> code(cells);
  for (int cz = 0; cz < rankNz_; ++cz)
    for (int cy = 0; cy < rankNy_; ++cy)
      for (int cx = 0; cx < rankNx_; ++cx) {
        const std::size_t c = linear(cx, cy, cz);
        code[c] = {mortonCode(static_cast<std::uint32_t>(cx), static_cast<std::uint32_t>(cy),
                              static_cast<std::uint32_t>(cz)),
                   static_cast<std::uint32_t>(c)};
      }
  std::sort(code.begin(), code.end());
  for (std::size_t r = 0; r < cells; ++r)
    rank_[code[r].second] = static_cast<std::uint32_t>(r);
}

void CellList::assignCells(const ParticleStore& store) {
  const std::size_t n = store.size();
  cellOfSlot_.resize(n);
#pragma omp parallel
  {
    const IndexRange share = threadShare(static_cast<std::ptrdiff_t>(n));
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k) {
      int cx, cy, cz;
      cellOf(store.x[k], store.y[k], store.z[k], cx, cy, cz);
      cellOfSlot_[k] = static_cast<std::uint32_t>(linear(cx, cy, cz));
    }
  }
}

void CellList::bin(ParticleStore& store, const PeriodicBox& box, double minCell) {
  setGeometry(store, box, minCell);
  assignCells(store);
  const std::size_t n = store.size();
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  count_.assign(cells, 0);
  for (std::size_t k = 0; k < n; ++k)
    ++count_[cellOfSlot_[k]];
  first_.assign(cells, 0);
  for (std::size_t c = 1; c < cells; ++c)
    first_[c] = first_[c - 1] + count_[c - 1];
  std::vector<std::uint32_t> fill(first_);
  slots_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    slots_[fill[cellOfSlot_[k]]++] = static_cast<std::uint32_t>(k);
  sorted_ = false;
}

void CellList::sortAndBin(ParticleStore& store, const PeriodicBox& box, double minCell) {
  setGeometry(store, box, minCell);
  const std::size_t n = store.size();
  // The row-major index of a cell does not depend on nz, so a rank table for more rows of
  // cells than the pile needs ranks its cells correctly.
  if (nx_ != rankNx_ || ny_ != rankNy_ || nz_ > rankNz_ || 2 * nz_ < rankNz_)
    rankCells();
  assignCells(store);
  // Sorted by (rank of the cell in the cell order, id): a counting sort on the cells' ranks,
  // then each cell's few spheres by id, so the order never depends on the previous slot order.
  std::vector<std::uint32_t>& start = rankStart_;
  start.assign(rank_.size() + 1, 0);
  for (std::size_t k = 0; k < n; ++k)
    ++start[rank_[cellOfSlot_[k]] + 1];
  for (std::size_t r = 0; r + 1 < start.size(); ++r)
    start[r + 1] += start[r];
  order_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    order_[start[rank_[cellOfSlot_[k]]]++] = static_cast<std::uint32_t>(k);
  const auto byId = [&](std::uint32_t a, std::uint32_t b) {
    return store.id[a] != store.id[b] ? store.id[a] < store.id[b] : a < b;
  };
  for (std::size_t begin = 0, end; begin < n; begin = end) {
    const std::uint32_t cell = cellOfSlot_[order_[begin]];
    for (end = begin + 1; end < n && cellOfSlot_[order_[end]] == cell; ++end) {
    }
    if (end - begin > 1)
      std::sort(order_.begin() + begin, order_.begin() + end, byId);
  }
  store.permute(order_);

  // Every cell's range, empty ones too, at its place in the cell order (start[r] is now the end
  // of rank r), so that cells following each other in the order make one run of slots.
  const std::size_t cells = static_cast<std::size_t>(nx_) * ny_ * nz_;
  first_.resize(cells);
  count_.resize(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    const std::uint32_t r = rank_[c];
    first_[c] = r == 0 ? 0 : start[r - 1];
    count_[c] = start[r] - first_[c];
  }
  slots_.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    slots_[k] = static_cast<std::uint32_t>(k);
  sorted_ = true;
}

} // namespace chute
