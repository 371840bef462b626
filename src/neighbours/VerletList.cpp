// Parallel, thread-count-independent construction of the half Verlet list.
#include "neighbours/VerletList.hpp"

#include <algorithm>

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
            for (std::uint32_t b = std::max<std::uint32_t>(cells.begin(xx, yy, zz),
                                                           static_cast<std::uint32_t>(a + 1));
                 b < cells.end(xx, yy, zz); ++b) {
              if (!aMobile && store.invMass[b] == 0.0)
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

  index(n);
}

void VerletList::index(std::size_t n) {
  firstBegin.assign(n + 1, 0);
  for (std::uint32_t a : i)
    ++firstBegin[a + 1];
  for (std::size_t a = 0; a < n; ++a)
    firstBegin[a + 1] += firstBegin[a];
  // Reverse index: for each slot, the pairs in which it is the second member, ascending.
  secondBegin.assign(n + 1, 0);
  for (std::uint32_t b : j)
    ++secondBegin[b + 1];
  for (std::size_t a = 0; a < n; ++a)
    secondBegin[a + 1] += secondBegin[a];
  secondPairs.resize(j.size());
  std::vector<std::uint32_t> fill(secondBegin.begin(), secondBegin.end() - 1);
  for (std::size_t k = 0; k < j.size(); ++k)
    secondPairs[fill[j[k]]++] = static_cast<std::uint32_t>(k);
}

} // namespace chute
