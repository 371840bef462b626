// Parallel, thread-count-independent construction of the half Verlet list, and its blocks.
#include "neighbours/VerletList.hpp"

#include <algorithm>
#include <bit>
#include <numeric>
#include <stdexcept>

#include <omp.h>

namespace chute {

void VerletList::build(const ParticleStore& store, const PeriodicBox& box,
                       const MortonCellList& cells, double cutoff) {
  const std::size_t n = store.size();
  const double cut2 = cutoff * cutoff;
  std::vector<std::vector<std::uint32_t>> localI, localJ;

#pragma omp parallel
  {
    const int nt = omp_get_num_threads();
    const int tid = omp_get_thread_num();
#pragma omp single
    {
      localI.assign(nt, {});
      localJ.assign(nt, {});
    }
    // Contiguous slot blocks, concatenated in order: the list is the same for any thread count.
    const std::size_t lo = n * tid / nt, hi = n * (tid + 1) / nt;
    auto& li = localI[tid];
    auto& lj = localJ[tid];
    li.reserve((hi - lo) * 8);
    lj.reserve((hi - lo) * 8);
    for (std::size_t a = lo; a < hi; ++a) {
      int cx, cy, cz;
      cells.cellOf(store.x[a], store.y[a], store.z[a], cx, cy, cz);
      const bool aMobile = store.invMass[a] > 0.0;
      const std::size_t start = lj.size();
      for (int dz = -1; dz <= 1; ++dz) {
        const int zz = cz + dz;
        if (zz < 0 || zz >= cells.nz())
          continue;
        for (int dy = -1; dy <= 1; ++dy) {
          const int yy = (cy + dy + cells.ny()) % cells.ny();
          for (int dx = -1; dx <= 1; ++dx) {
            const int xx = (cx + dx + cells.nx()) % cells.nx();
            for (std::uint32_t m = cells.begin(xx, yy, zz); m < cells.end(xx, yy, zz); ++m) {
              const std::uint32_t b = cells.slot(m);
              if (b <= a || (!aMobile && store.invMass[b] == 0.0))
                continue;
              const double ddx = box.wrapDx(store.x[a] - store.x[b]);
              const double ddy = box.wrapDy(store.y[a] - store.y[b]);
              const double ddz = store.z[a] - store.z[b];
              if (ddx * ddx + ddy * ddy + ddz * ddz < cut2)
                lj.push_back(b);
            }
          }
        }
      }
      std::sort(lj.begin() + static_cast<std::ptrdiff_t>(start), lj.end());
      li.resize(lj.size(), static_cast<std::uint32_t>(a));
    }
  }

  std::size_t total = 0;
  for (const auto& l : localJ)
    total += l.size();
  i.clear();
  j.clear();
  i.reserve(total);
  j.reserve(total);
  for (std::size_t t = 0; t < localI.size(); ++t) {
    i.insert(i.end(), localI[t].begin(), localI[t].end());
    j.insert(j.end(), localJ[t].begin(), localJ[t].end());
  }

  arrangeInBlocks(n);
}

std::size_t VerletList::blockSlotsFor(std::size_t n) {
  return std::clamp<std::size_t>(std::bit_ceil(std::max<std::size_t>(n / 16, 1)), 64, 512);
}

std::vector<std::uint32_t> VerletList::arrangeInBlocks(std::size_t n) {
  const std::size_t pairs = i.size();
  blockSlots = blockSlotsFor(n);
  const std::size_t block = blockSlots;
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

  // Blocks: the pairs whose first member lies in one run of block slots, contiguous in
  // canonical order. Slots are Morton-ordered, so a block is a compact blob of the pile.
  const std::size_t blocks = (n + block - 1) / block;
  blockPairBegin.assign(blocks + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    ++blockPairBegin[i[k] / block + 1];
  for (std::size_t b = 0; b < blocks; ++b)
    blockPairBegin[b + 1] += blockPairBegin[b];

  // Pairs reaching into another block, by the block of their second member, ascending.
  crossBegin.assign(blocks + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    if (i[k] / block != j[k] / block)
      ++crossBegin[j[k] / block + 1];
  for (std::size_t b = 0; b < blocks; ++b)
    crossBegin[b + 1] += crossBegin[b];
  crossPairs.resize(crossBegin[blocks]);
  std::vector<std::uint32_t> fill(crossBegin.begin(), crossBegin.end() - 1);
  for (std::size_t k = 0; k < pairs; ++k)
    if (i[k] / block != j[k] / block)
      crossPairs[fill[j[k] / block]++] = static_cast<std::uint32_t>(k);
  return from;
}

} // namespace chute
