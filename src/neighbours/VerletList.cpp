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
// The 13 cell offsets of a half stencil: with the cell itself, every pair of neighbouring
// cells is visited exactly once (the box has at least 3 cells in x and y, so the 26 offsets
// reach 26 different cells).
struct Offset {
  int dx, dy, dz;
};
constexpr Offset kHalfStencil[13] = {{1, 0, 0},  {-1, 1, 0}, {0, 1, 0},  {1, 1, 0}, {-1, -1, 1},
                                     {0, -1, 1}, {1, -1, 1}, {-1, 0, 1}, {0, 0, 1}, {1, 0, 1},
                                     {-1, 1, 1}, {0, 1, 1},  {1, 1, 1}};

int wrapCell(int c, int n) {
  return c < 0 ? c + n : (c >= n ? c - n : c);
}
} // namespace

void VerletList::build(const ParticleStore& store, const PeriodicBox& box,
                       const MortonCellList& cells, double cutoff) {
  const std::size_t n = store.size();
  const double cut2 = cutoff * cutoff;
  const int nx = cells.nx(), ny = cells.ny(), nz = cells.nz();
  const double *x = store.x.data(), *y = store.y.data(), *z = store.z.data();
  const double* im = store.invMass.data();
  auto& found = scratch_.found;

  // Cell pairs, each visited once: a pair of particles is found once, from whichever cell
  // holds it, and stored as (smaller slot, larger slot). The distance is the force loop's
  // (nearest image of the difference), and it is symmetric, so the pair set is exactly that
  // of a test of every particle against every other.
  ItemCounter rows(static_cast<std::ptrdiff_t>(nz) * ny);
#pragma omp parallel
  {
#pragma omp single
    found.resize(static_cast<std::size_t>(omp_get_num_threads()));
    auto& out = found[static_cast<std::size_t>(omp_get_thread_num())];
    std::size_t used = 0; // entries of out written; out is sized ahead, so writes need no checks
    // The candidates of one cell: its own particles first, then those of its 13 forward
    // neighbours, copied contiguously so that the distance test is one SIMD loop. Within a build
    // the buffers only grow (their capacity checks were a sixth of the build when filled by
    // push_back).
    std::vector<std::uint32_t> slot, hit;
    AlignedVector<double> cx_, cy_, cz_, cim;
    std::size_t count = 0;
    const auto take = [&](std::uint32_t m0, std::uint32_t m1) {
      if (count + (m1 - m0) > slot.size()) {
        const std::size_t grown = 2 * (count + (m1 - m0));
        slot.resize(grown), hit.resize(grown);
        cx_.resize(grown), cy_.resize(grown), cz_.resize(grown), cim.resize(grown);
      }
      for (std::uint32_t m = m0; m < m1; ++m, ++count) {
        const std::uint32_t b = cells.slot(m);
        slot[count] = b;
        cx_[count] = x[b], cy_[count] = y[b], cz_[count] = z[b], cim[count] = im[b];
      }
    };
    std::ptrdiff_t row = 0;
    while (rows.claim(row)) {
      const int cz = static_cast<int>(row / ny), cy = static_cast<int>(row % ny);
      // The row-major start of each stencil offset's row of cells (-1 above the top), once per
      // row rather than per cell.
      std::ptrdiff_t rowOf[13];
      for (int o = 0; o < 13; ++o) {
        const int zz = cz + kHalfStencil[o].dz, yy = wrapCell(cy + kHalfStencil[o].dy, ny);
        rowOf[o] = zz >= nz ? -1 : std::ptrdiff_t{nx} * (yy + std::ptrdiff_t{ny} * zz);
      }
      const std::ptrdiff_t ownRow = static_cast<std::ptrdiff_t>(row) * nx;
      for (int cx = 0; cx < nx; ++cx) {
        const std::uint32_t m0 = cells.beginAt(ownRow + cx), m1 = cells.endAt(ownRow + cx);
        if (m0 == m1)
          continue;
        count = 0;
        take(m0, m1);
        for (int o = 0; o < 13; ++o)
          if (rowOf[o] >= 0) {
            const std::size_t c = rowOf[o] + wrapCell(cx + kHalfStencil[o].dx, nx);
            take(cells.beginAt(c), cells.endAt(c));
          }
        const double *px = cx_.data(), *py = cy_.data(), *pz = cz_.data(), *pm = cim.data();
        std::uint32_t* h = hit.data();
        const std::size_t own = m1 - m0;
        // Room for every pair this cell can add, so the writes below need no checks.
        if (used + 2 * own * count > out.size())
          out.resize(2 * (used + 2 * own * count));
        for (std::size_t p = 0; p < own; ++p) {
          const double ax = px[p], ay = py[p], az = pz[p];
          const bool aBed = pm[p] == 0.0;
#pragma omp simd
          for (std::size_t q = p + 1; q < count; ++q) {
            const double ddx = box.wrapDx(ax - px[q]), ddy = box.wrapDy(ay - py[q]);
            const double ddz = az - pz[q];
            h[q] = ddx * ddx + ddy * ddy + ddz * ddz < cut2 && !(aBed && pm[q] == 0.0);
          }
          const std::uint32_t a = slot[p];
          std::uint32_t* w = out.data() + used;
          for (std::size_t q = p + 1; q < count; ++q)
            if (h[q]) {
              w[0] = std::min(a, slot[q]);
              w[1] = std::max(a, slot[q]);
              w += 2;
            }
          used = static_cast<std::size_t>(w - out.data());
        }
      }
    }
    out.resize(used);
  }

  // Canonical (i, j) order: a counting sort on i, then each i's few partners sorted by j. Each
  // thread counts the pairs of some of the found parts by first member; the counts give each
  // (first member, part) its run of the list, and the parts' pairs are written there. The j sort
  // makes the result a function of the pair set alone, whatever the thread count.
  std::vector<std::uint32_t>& begin = firstBegin; // kept: the history carry looks pairs up by it
  auto& counts = scratch_.counts;
  const std::size_t parts = found.size();
  counts.resize(parts);
  begin.assign(n + 1, 0u);
#pragma omp parallel
  {
    const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t team = static_cast<std::size_t>(omp_get_num_threads());
    for (std::size_t p = me; p < parts; p += team) {
      counts[p].assign(n, 0u);
      const auto& part = found[p];
      for (std::size_t q = 0; q < part.size(); q += 2)
        ++counts[p][part[q]];
    }
#pragma omp barrier
    // Each part's count becomes its offset inside the run of its first member.
    const IndexRange slots = threadShare(static_cast<std::ptrdiff_t>(n), 1);
    for (std::ptrdiff_t a = slots.begin; a < slots.end; ++a) {
      std::uint32_t sum = 0;
      for (std::size_t p = 0; p < parts; ++p) {
        const std::uint32_t c = counts[p][a];
        counts[p][a] = sum;
        sum += c;
      }
      begin[a + 1] = sum;
    }
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t a = 0; a < n; ++a)
        begin[a + 1] += begin[a];
      i.resize(begin[n]);
      j.resize(begin[n]);
    }
    for (std::size_t p = me; p < parts; p += team) {
      const auto& part = found[p];
      auto& offset = counts[p];
      for (std::size_t q = 0; q < part.size(); q += 2) {
        const std::uint32_t a = part[q];
        const std::uint32_t k = begin[a] + offset[a]++;
        i[k] = a;
        j[k] = part[q + 1];
      }
    }
#pragma omp barrier
    for (std::ptrdiff_t a = slots.begin; a < slots.end; ++a)
      std::sort(j.begin() + begin[a], j.begin() + begin[a + 1]);
  }

  blockSlots = blockSlotsFor(n);
  indexBlocks(n);
}

std::size_t VerletList::bytes() const {
  return heapBytes(i, j, blockPairBegin, crossBegin, crossPairs, firstBegin, scratch_.crossPlace) +
         heapBytes(scratch_.found) + heapBytes(scratch_.counts);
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
  // canonical order. Slots are Morton-ordered, so a block is a compact blob of the pile.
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
      crossPairs.resize(offset);
    }
    for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
      if (i[k] >> shift != j[k] >> shift)
        crossPairs[mine[j[k] >> shift]++] = static_cast<std::uint32_t>(k);
  }
}

} // namespace chute
