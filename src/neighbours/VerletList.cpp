// Parallel, thread-count-independent construction of the half Verlet list, and its colouring.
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

  colour(n);
}

namespace {
// The lowest colour not set in `forbidden` (words of 64 colours each), or -1 when all are.
long lowestFree(const std::uint64_t* forbidden, std::size_t words) {
  for (std::size_t w = 0; w < words; ++w)
    if (~forbidden[w] != 0)
      return static_cast<long>(w * 64 + static_cast<std::size_t>(std::countr_zero(~forbidden[w])));
  return -1;
}
void setColour(std::uint64_t* bits, long c) {
  bits[c / 64] |= std::uint64_t{1} << (c % 64);
}
} // namespace

std::size_t VerletList::blockSlotsFor(std::size_t n) {
  return std::clamp<std::size_t>(std::bit_ceil(std::max<std::size_t>(n / 16, 1)), 64, 512);
}

std::vector<std::uint32_t> VerletList::colour(std::size_t n) {
  const std::size_t pairs = i.size();
  blockSlots = blockSlotsFor(n);
  const std::size_t block = blockSlots;
  // Canonical order first: by (i, j), which is how build() leaves the pairs.
  std::vector<std::uint32_t> from(pairs);
  std::iota(from.begin(), from.end(), 0u);
  const auto before = [&](std::uint32_t a, std::uint32_t b) {
    return i[a] != i[b] ? i[a] < i[b] : j[a] < j[b];
  };
  if (!std::is_sorted(from.begin(), from.end(), before))
    std::sort(from.begin(), from.end(), before);

  // Blocks: the pairs whose first member lies in one run of block slots, contiguous in
  // canonical order. Slots are Morton-ordered, so a block is a compact blob of the pile.
  const std::size_t blocks = (n + block - 1) / block;
  std::vector<std::uint32_t> blockStart(blocks + 1, 0);
  for (std::size_t m = 0; m < pairs; ++m)
    ++blockStart[i[from[m]] / block + 1];
  for (std::size_t b = 0; b < blocks; ++b)
    blockStart[b + 1] += blockStart[b];

  // Inside each block, greedy edge colouring: a pair takes the lowest colour free at both of its
  // slots. A slot with d pairs blocks at most d - 1 colours, so 2 maxDegree - 1 always suffice.
  std::vector<std::uint32_t> degree(n, 0);
  for (std::size_t k = 0; k < pairs; ++k) {
    ++degree[i[k]];
    ++degree[j[k]];
  }
  const std::uint32_t maxDegree = n ? *std::max_element(degree.begin(), degree.end()) : 0;
  const std::size_t words = std::max<std::size_t>(1, (2 * std::size_t{maxDegree} + 63) / 64);
  std::vector<std::uint64_t> taken(n * words, 0);
  std::vector<std::uint32_t> pairColour(pairs); // by canonical position
  std::vector<std::uint32_t> blockGroups(blocks, 0);
  std::vector<std::uint64_t> both(words);
  for (std::size_t b = 0; b < blocks; ++b) {
    for (std::size_t m = blockStart[b]; m < blockStart[b + 1]; ++m) {
      const std::uint32_t k = from[m];
      for (std::size_t w = 0; w < words; ++w)
        both[w] = taken[i[k] * words + w] | taken[j[k] * words + w];
      const long c = lowestFree(both.data(), words);
      setColour(&taken[i[k] * words], c);
      setColour(&taken[j[k] * words], c);
      pairColour[m] = static_cast<std::uint32_t>(c);
      blockGroups[b] = std::max(blockGroups[b], static_cast<std::uint32_t>(c + 1));
    }
    for (std::size_t m = blockStart[b]; m < blockStart[b + 1]; ++m) // reset for the next block
      for (const std::uint32_t p : {i[from[m]], j[from[m]]})
        std::fill_n(&taken[p * words], words, 0);
  }

  // Final order: block, pair colour, canonical. Every level is a stable bucket sort, so the
  // result depends on the pair set alone.
  std::vector<std::uint32_t> sorted(pairs);
  groupBegin.assign(1, 0);
  blockGroupBegin.assign(1, 0);
  std::vector<std::uint32_t> count;
  for (std::size_t b = 0; b < blocks; ++b) {
    count.assign(blockGroups[b] + 1, 0);
    for (std::size_t m = blockStart[b]; m < blockStart[b + 1]; ++m)
      ++count[pairColour[m] + 1];
    for (std::size_t g = 0; g < blockGroups[b]; ++g)
      count[g + 1] += count[g];
    const std::size_t base = blockStart[b];
    for (std::size_t g = 0; g < blockGroups[b]; ++g)
      groupBegin.push_back(static_cast<std::uint32_t>(base + count[g + 1]));
    for (std::size_t m = blockStart[b]; m < blockStart[b + 1]; ++m)
      sorted[base + count[pairColour[m]]++] = from[m];
    blockGroupBegin.push_back(static_cast<std::uint32_t>(groupBegin.size() - 1));
  }

  AlignedVector<std::uint32_t> ni(pairs), nj(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    ni[k] = i[sorted[k]];
    nj[k] = j[sorted[k]];
  }
  i.swap(ni);
  j.swap(nj);

  // Pairs reaching into another block, by their second member (ascending pair index).
  crossBegin.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    if (i[k] / block != j[k] / block)
      ++crossBegin[j[k] + 1];
  for (std::size_t p = 0; p < n; ++p)
    crossBegin[p + 1] += crossBegin[p];
  crossPairs.resize(crossBegin[n]);
  std::vector<std::uint32_t> fill(crossBegin.begin(), crossBegin.end() - 1);
  for (std::size_t k = 0; k < pairs; ++k)
    if (i[k] / block != j[k] / block)
      crossPairs[fill[j[k]]++] = static_cast<std::uint32_t>(k);
  return sorted;
}

} // namespace chute
