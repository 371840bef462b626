// Cell list whose cells are the particle array itself, sorted in a cell order (row by row, the
// default, or along a Morton curve), or, between reorders, an index of slots per cell.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "particles/HeapBytes.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

// The order of the cells, and so of the particles, in memory after a reorder: along the Morton
// curve, or row-major (x fastest, then y, then z), in which a sphere's partners in the next row
// and layer lie at nearly constant strides (measured faster, README "Performance").
enum class CellOrder { Morton, Rows };

// After sortAndBin() the particles of each cell occupy one contiguous slot range, and cells
// that are close in space are close in memory, so the neighbour build and the force loop touch
// memory nearly in order.
class CellList {
public:
  // The 27-cell stencil with periodic wrap visits each cell once only with 3 or more cells
  // along x and y.
  static constexpr int kMinCellsAcross = 3;
  // Cells along a periodic side of the given length, each at least minCell wide.
  static int cellsAcross(double length, double minCell) {
    return static_cast<int>(std::floor(length / minCell));
  }

  explicit CellList(CellOrder order) : cellOrder_(order) {}
  // Folds positions into the box, sorts the store by (rank of the cell in the cell order, id),
  // and records the slot range of every cell. Cells are at least minCell wide in every direction.
  void sortAndBin(ParticleStore& store, const PeriodicBox& box, double minCell);
  // The same binning without moving particles (for rebuilds between reorders): folds positions
  // and lists each cell's slots, ascending.
  void bin(ParticleStore& store, const PeriodicBox& box, double minCell);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  // The slots of cell (cx, cy, cz) are slot(m) for m in [begin, end).
  std::uint32_t begin(int cx, int cy, int cz) const { return beginAt(linear(cx, cy, cz)); }
  std::uint32_t end(int cx, int cy, int cz) const { return endAt(linear(cx, cy, cz)); }
  // The same by row-major cell index, cx + nx (cy + ny cz).
  std::uint32_t beginAt(std::size_t c) const { return first_[c]; }
  std::uint32_t endAt(std::size_t c) const { return first_[c] + count_[c]; }
  std::uint32_t slot(std::uint32_t m) const { return slots_[m]; }
  const std::uint32_t* slots() const { return slots_.data(); }
  // True after sortAndBin (slot(m) == m: the cells are contiguous runs of the store), false
  // after bin.
  bool sorted() const { return sorted_; }
  // True if the cells follow each other in row-major order in the list (row order, or between
  // reorders, when bin lists them so), so that a row of cells is one run of it.
  bool rowMajor() const { return !sorted_ || cellOrder_ == CellOrder::Rows; }
  void cellOf(double x, double y, double z, int& cx, int& cy, int& cz) const;
  // The permutation of the last sort: new slot k held old slot order()[k].
  const std::vector<std::uint32_t>& order() const { return order_; }
  std::size_t bytes() const {
    return heapBytes(first_, count_, order_, slots_, rank_, rankStart_, cellOfSlot_);
  }

  static std::uint64_t mortonCode(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz);

private:
  std::size_t linear(int cx, int cy, int cz) const {
    return static_cast<std::size_t>(cx) +
           static_cast<std::size_t>(nx_) *
               (static_cast<std::size_t>(cy) +
                static_cast<std::size_t>(ny_) * static_cast<std::size_t>(cz));
  }
  int nx_ = 0, ny_ = 0, nz_ = 0;
  double wx_ = 1, wy_ = 1, wz_ = 1, zlo_ = 0;
  // Place range in the list of each cell, indexed by the row-major cell index. The cells follow
  // each other in the cell order (after a reorder) or row-major (after bin), empty cells
  // included at their place, so cells consecutive in that order make one run of places.
  std::vector<std::uint32_t> first_, count_;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> slots_; // identity after sortAndBin
  bool sorted_ = false;
  // Rank in the cell order of each row-major cell of an nx x ny x rankNz_ grid (rankNz_ >= nz_),
  // and the binning's scratch, kept between rebuilds.
  std::vector<std::uint32_t> rank_, rankStart_, cellOfSlot_;
  int rankNx_ = 0, rankNy_ = 0, rankNz_ = 0;
  CellOrder cellOrder_;
  void rankCells();
  // The row-major cell of every slot into cellOfSlot_, in parallel.
  void assignCells(const ParticleStore& store);
  void setGeometry(ParticleStore& store, const PeriodicBox& box, double minCell);
};

} // namespace chute
