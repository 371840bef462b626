// Parallel, thread-count-independent construction of the half Verlet list, and its blocks.
#include "neighbours/VerletList.hpp"

#include <algorithm>
#include <bit>
#include <numeric>
#include <stdexcept>

#include <omp.h>

#include "parallel/ThreadShare.hpp"
#include "particles/HeapBytes.hpp"

namespace chute {

namespace {
// A run [begin, end) of the cell list, in its order m.
struct Window {
  std::uint32_t begin, end;
};

// Appends [begin, end) to the runs w[0 .. runs), merged with the last run if it follows it.
void appendRun(Window* w, int& runs, std::uint32_t begin, std::uint32_t end) {
  if (begin == end)
    return;
  if (runs > 0 && w[runs - 1].end == begin)
    w[runs - 1].end = end;
  else
    w[runs++] = {begin, end};
}

// The rows of cells around row (cy, cz), as row-major indices in ascending order (the box has at
// least 3 cells in y, so they are different rows; there is no wrap in z). Returns their number.
int rowsAround(int cy, int cz, int ny, int nz, std::size_t* rows) {
  int yy[3] = {cy - 1, cy, cy + 1};
  if (cy == 0)
    yy[0] = cy, yy[1] = cy + 1, yy[2] = ny - 1;
  else if (cy == ny - 1)
    yy[0] = 0, yy[1] = cy - 1, yy[2] = cy;
  int count = 0;
  for (int zz = std::max(cz - 1, 0); zz <= std::min(cz + 1, nz - 1); ++zz)
    for (const int y : yy)
      rows[count++] = static_cast<std::size_t>(y) + static_cast<std::size_t>(ny) * zz;
  return count;
}

// The 27 cells around cell `own` (column cx; 27 different cells: the box has at least 3 cells in
// x and y) as runs of the cell list, cells that follow each other in the list merged into one
// run. When the list is row-major (row order, or between reorders), each row of the 3 x 3 gives
// one run, or two where x wraps (one again when nx = 3), and the runs ascend. Along the Morton
// curve each cell is a run, the cell itself first. Returns the number of runs.
int windowsAround(const CellList& cells, const std::size_t* rows, int rowCount, std::size_t own,
                  int cx, Window* w) {
  const std::size_t nx = static_cast<std::size_t>(cells.nx());
  const std::size_t x = static_cast<std::size_t>(cx);
  int runs = 0;
  if (cells.rowMajor()) {
    for (int r = 0; r < rowCount; ++r) {
      const std::size_t base = rows[r] * nx;
      if (x == 0) {
        appendRun(w, runs, cells.beginAt(base), cells.endAt(base + 1));
        appendRun(w, runs, cells.beginAt(base + nx - 1), cells.endAt(base + nx - 1));
      } else if (x == nx - 1) {
        appendRun(w, runs, cells.beginAt(base), cells.endAt(base));
        appendRun(w, runs, cells.beginAt(base + x - 1), cells.endAt(base + x));
      } else {
        appendRun(w, runs, cells.beginAt(base + x - 1), cells.endAt(base + x + 1));
      }
    }
    return runs;
  }
  appendRun(w, runs, cells.beginAt(own), cells.endAt(own));
  const std::size_t columns[3] = {x == 0 ? nx - 1 : x - 1, x, x + 1 == nx ? 0 : x + 1};
  for (int r = 0; r < rowCount; ++r)
    for (const std::size_t column : columns) {
      const std::size_t c = rows[r] * nx + column;
      if (c != own)
        appendRun(w, runs, cells.beginAt(c), cells.endAt(c));
    }
  return runs;
}
} // namespace

void VerletList::build(const ParticleStore& store, const PeriodicBox& box, const CellList& cells,
                       double cutoff) {
  const std::size_t n = store.size();
  const double cut2 = cutoff * cutoff;
  const int nx = cells.nx(), ny = cells.ny(), nz = cells.nz();
  const std::uint32_t* slotOf = cells.slots();
  const bool sorted = cells.sorted();
  auto& found = scratch_.found;
  auto& partners = scratch_.partners;
  auto& where = scratch_.where;
  auto& rowPart = scratch_.rowPart;
  const std::ptrdiff_t rowCount = static_cast<std::ptrdiff_t>(nz) * ny;
  partners.resize(n);
  where.resize(n);
  rowPart.resize(static_cast<std::size_t>(rowCount));

  // Each sphere's partners are those of larger slot within the cutoff (the force loop's nearest
  // image distance), so each pair is found once, from its first member; they come out ascending
  // when the runs ascend and the cell list's places are the store's slots (row order, after a
  // reorder). For each cell, the candidates (the 27 cells around it as runs of the list; after a
  // reorder only the places after the cell's first sphere) are copied into a contiguous buffer, so
  // that the distance test is one SIMD loop per sphere. A thread claims rows of cells and writes
  // the partners of their spheres into its own part, noting where. Within a build the buffers only
  // grow.
  const double *x = store.x.data(), *y = store.y.data(), *z = store.z.data();
  const double* im = store.invMass.data();
  ItemCounter rows(rowCount);
#pragma omp parallel
  {
#pragma omp single
    found.resize(static_cast<std::size_t>(omp_get_num_threads()));
    const std::uint32_t me = static_cast<std::uint32_t>(omp_get_thread_num());
    auto& out = found[me];
    std::size_t used = 0; // entries of out written; out is sized ahead, so writes need no checks
    std::vector<std::uint32_t> slot, hit;
    AlignedVector<double> cx_, cy_, cz_, cim;
    Window w[27];
    std::size_t around9[9];
    std::ptrdiff_t row = 0;
    while (rows.claim(row)) {
      rowPart[static_cast<std::size_t>(row)] = me;
      const int cz = static_cast<int>(row / ny), cy = static_cast<int>(row % ny);
      const int rowsNear = rowsAround(cy, cz, ny, nz, around9);
      for (int cx = 0; cx < nx; ++cx) {
        const std::size_t own = static_cast<std::size_t>(row) * nx + cx;
        const std::uint32_t m0 = cells.beginAt(own), m1 = cells.endAt(own);
        if (m0 == m1)
          continue;
        const int runs = windowsAround(cells, around9, rowsNear, own, cx, w);
        // After a reorder a larger slot is a later place, so the candidates of sphere m0 + t
        // start at t in the buffer, which begins at place m0 + 1.
        const std::uint32_t from = sorted ? m0 + 1 : 0;
        std::size_t count = 0;
        for (int r = 0; r < runs; ++r)
          count += w[r].end - std::min(w[r].end, std::max(w[r].begin, from));
        if (count > slot.size()) {
          const std::size_t grown = 2 * count;
          slot.resize(grown), hit.resize(grown);
          cx_.resize(grown), cy_.resize(grown), cz_.resize(grown), cim.resize(grown);
        }
        std::size_t t = 0;
        for (int r = 0; r < runs; ++r)
          for (std::uint32_t m = std::max(w[r].begin, from); m < w[r].end; ++m, ++t) {
            const std::uint32_t b = slotOf[m];
            slot[t] = b;
            cx_[t] = x[b], cy_[t] = y[b], cz_[t] = z[b], cim[t] = im[b];
          }
        // Room for every partner this cell's spheres can have, so the writes below need no
        // checks.
        if (used + (m1 - m0) * count > out.size())
          out.resize(2 * (used + (m1 - m0) * count));
        const double *px = cx_.data(), *py = cy_.data(), *pz = cz_.data(), *pm = cim.data();
        const std::uint32_t* ps = slot.data();
        std::uint32_t* h = hit.data();
        for (std::uint32_t p = m0; p < m1; ++p) {
          const std::uint32_t a = slotOf[p];
          const double ax = x[a], ay = y[a], az = z[a];
          const bool aBed = im[a] == 0.0;
          const std::size_t q0 = sorted ? p - m0 : 0;
#pragma omp simd
          for (std::size_t q = q0; q < count; ++q) {
            const double ddx = box.wrapDx(ax - px[q]), ddy = box.wrapDy(ay - py[q]);
            const double ddz = az - pz[q];
            h[q] = ddx * ddx + ddy * ddy + ddz * ddz < cut2 && !(aBed && pm[q] == 0.0) && ps[q] > a;
          }
          std::uint32_t* o = out.data() + used;
          for (std::size_t q = q0; q < count; ++q)
            if (h[q]) // rarely taken in a dilute flow, where a branch beats a branchless store
              *o++ = ps[q];
          where[p] = static_cast<std::uint32_t>(used);
          partners[a] = static_cast<std::uint32_t>(o - (out.data() + used));
          used = static_cast<std::size_t>(o - out.data());
        }
      }
    }
  }

  // Canonical (i, j) order: first members ascending (each sphere's run placed by a prefix sum
  // of the partner counts), partners ascending within a run (sorted here unless they were found
  // so). The result is a function of the pair set alone, whatever the thread count.
  const bool foundAscending = sorted && cells.rowMajor();
  std::vector<std::uint32_t>& begin = firstBegin; // kept: the history carry looks pairs up by it
  begin.resize(n + 1);
  begin[0] = 0;
  for (std::size_t a = 0; a < n; ++a)
    begin[a + 1] = begin[a] + partners[a];
  resizeWithHeadroom(i, begin[n]);
  resizeWithHeadroom(j, begin[n]);
#pragma omp parallel
  {
    const IndexRange share = threadShare(rowCount, 1);
    for (std::ptrdiff_t row = share.begin; row < share.end; ++row) {
      const std::uint32_t* part = found[rowPart[static_cast<std::size_t>(row)]].data();
      for (int cx = 0; cx < nx; ++cx) {
        const std::size_t own = static_cast<std::size_t>(row) * nx + cx;
        for (std::uint32_t p = cells.beginAt(own); p < cells.endAt(own); ++p) {
          const std::uint32_t a = slotOf[p], k0 = begin[a], k1 = begin[a + 1];
          std::copy(part + where[p], part + where[p] + (k1 - k0), j.begin() + k0);
          std::fill(i.begin() + k0, i.begin() + k1, a);
          if (!foundAscending)
            std::sort(j.begin() + k0, j.begin() + k1);
        }
      }
    }
  }

  blockSlots = blockSlotsFor(n);
  indexBlocks(n);
}

std::size_t VerletList::bytes() const {
  return heapBytes(i, j, blockPairBegin, crossBegin, crossPairs, firstBegin, scratch_.crossPlace) +
         heapBytes(scratch_.found) + heapBytes(scratch_.partners, scratch_.where, scratch_.rowPart);
}

std::size_t VerletList::blockSlotsFor(std::size_t n) {
  return std::clamp<std::size_t>(std::bit_ceil(std::max<std::size_t>(n / 16, 1)), 64, 512);
}

std::vector<std::uint32_t> VerletList::arrangeInBlocks(std::size_t n) {
  const std::size_t pairs = i.size();
  blockSlots = blockSlotsFor(n);
  // Canonical order, by (i, j), which is how build() leaves the pairs. Consecutive pairs then
  // share their first member, which keeps the sum's particle data in cache (measured faster
  // than an edge-coloured order, README).
  std::vector<std::uint32_t> from(pairs);
  std::iota(from.begin(), from.end(), 0u);
  const auto before = [&](std::uint32_t a, std::uint32_t b) {
    return i[a] != i[b] ? i[a] < i[b] : j[a] < j[b];
  };
  if (!std::is_sorted(from.begin(), from.end(), before)) {
    std::sort(from.begin(), from.end(), before);
    AlignedVector<std::uint32_t> ni(pairs), nj(pairs);
    for (std::size_t k = 0; k < pairs; ++k) {
      ni[k] = i[from[k]];
      nj[k] = j[from[k]];
    }
    i.swap(ni);
    j.swap(nj);
  }
  firstBegin.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    ++firstBegin[i[k] + 1];
  for (std::size_t a = 0; a < n; ++a)
    firstBegin[a + 1] += firstBegin[a];
  indexBlocks(n);
  return from;
}

void VerletList::indexBlocks(std::size_t n) {
  const std::size_t pairs = i.size();
  const std::size_t block = blockSlots;
  const int shift = std::countr_zero(block); // blocks are a power of two: slot >> shift

  // Blocks: the pairs whose first member lies in one run of block slots, contiguous in
  // canonical order. Slots are in cell order, so a block is a compact piece of the pile.
  const std::size_t blocks = (n + block - 1) / block;
  blockPairBegin.resize(blocks + 1);
  for (std::size_t b = 0; b <= blocks; ++b)
    blockPairBegin[b] = firstBegin[std::min(b * block, n)];

  // Pairs reaching into another block, by the block of their second member, ascending: each
  // thread counts its static share of the list by destination block, and the counts, taken in
  // thread order, give each share its place among a block's incoming pairs.
  std::vector<std::uint32_t>& place = scratch_.crossPlace;
  crossBegin.assign(blocks + 1, 0);
#pragma omp parallel
  {
    const IndexRange share = threadShare(static_cast<std::ptrdiff_t>(pairs), 1);
    const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
#pragma omp single
    place.assign(team * blocks, 0u);
    std::uint32_t* mine = place.data() + me * blocks;
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
      if (i[k] >> shift != j[k] >> shift)
        ++mine[j[k] >> shift];
#pragma omp barrier
#pragma omp single
    {
      std::uint32_t offset = 0;
      for (std::size_t b = 0; b < blocks; ++b) {
        crossBegin[b] = offset;
        for (std::size_t t = 0; t < team; ++t) {
          const std::uint32_t c = place[t * blocks + b];
          place[t * blocks + b] = offset;
          offset += c;
        }
      }
      crossBegin[blocks] = offset;
      resizeWithHeadroom(crossPairs, offset);
    }
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
      if (i[k] >> shift != j[k] >> shift)
        crossPairs[mine[j[k] >> shift]++] = static_cast<std::uint32_t>(k);
  }
}

} // namespace chute
