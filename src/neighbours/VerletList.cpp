// Parallel, thread-count-independent construction of the half Verlet list, and its colouring.
#include "neighbours/VerletList.hpp"

#include <algorithm>
#include <bit>
#include <numeric>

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

std::vector<std::uint32_t> VerletList::colour(std::size_t n) {
  const std::size_t pairs = i.size();
  // Canonical order first: by (i, j), which is how build() leaves the pairs.
  std::vector<std::uint32_t> from(pairs);
  std::iota(from.begin(), from.end(), 0u);
  const auto before = [&](std::uint32_t a, std::uint32_t b) {
    return i[a] != i[b] ? i[a] < i[b] : j[a] < j[b];
  };
  if (!std::is_sorted(from.begin(), from.end(), before))
    std::sort(from.begin(), from.end(), before);

  // Greedy edge colouring: each pair takes the lowest colour free at both of its slots. A slot
  // with d pairs blocks at most d - 1 colours, so 2 * maxDegree - 1 colours always suffice.
  std::vector<std::uint32_t> degree(n, 0);
  for (std::size_t k = 0; k < pairs; ++k) {
    ++degree[i[k]];
    ++degree[j[k]];
  }
  const std::uint32_t maxDegree = n ? *std::max_element(degree.begin(), degree.end()) : 0;
  const std::size_t words = std::max<std::size_t>(1, (2 * std::size_t{maxDegree} + 63) / 64);
  std::vector<std::uint64_t> taken(n * words, 0);
  std::vector<std::uint32_t> colourOf(pairs);
  std::uint32_t colours = 0;
  for (std::size_t m = 0; m < pairs; ++m) {
    const std::uint32_t k = from[m];
    std::uint64_t* ta = &taken[i[k] * words];
    std::uint64_t* tb = &taken[j[k] * words];
    for (std::size_t w = 0; w < words; ++w) {
      const std::uint64_t free = ~(ta[w] | tb[w]);
      if (free == 0)
        continue;
      const int bit = std::countr_zero(free);
      ta[w] |= std::uint64_t{1} << bit;
      tb[w] |= std::uint64_t{1} << bit;
      colourOf[k] = static_cast<std::uint32_t>(w * 64 + static_cast<std::size_t>(bit));
      colours = std::max(colours, colourOf[k] + 1);
      break;
    }
  }

  // Stable counting sort by colour keeps the canonical order inside each colour.
  colourBegin.assign(std::size_t{colours} + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k)
    ++colourBegin[colourOf[k] + 1];
  for (std::size_t c = 0; c < colours; ++c)
    colourBegin[c + 1] += colourBegin[c];
  std::vector<std::uint32_t> fill(colourBegin.begin(), colourBegin.end() - 1);
  std::vector<std::uint32_t> sorted(pairs);
  for (std::size_t m = 0; m < pairs; ++m)
    sorted[fill[colourOf[from[m]]]++] = from[m];
  AlignedVector<std::uint32_t> ni(pairs), nj(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    ni[k] = i[sorted[k]];
    nj[k] = j[sorted[k]];
  }
  i.swap(ni);
  j.swap(nj);
  return sorted;
}

} // namespace chute
