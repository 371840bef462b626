// Baseline force accumulations for the benchmarks: atomics, thread-private arrays, gather.
#include "AccumulationBaselines.hpp"

#include <algorithm>

#include <omp.h>

namespace chute::bench {

void accumulateAtomic(const VerletList& list, const PairForceArrays& pairs, ParticleStore& store) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  const std::ptrdiff_t touching = static_cast<std::ptrdiff_t>(pairs.touchingPairs);
  double* f[6] = {store.fx.data(), store.fy.data(), store.fz.data(),
                  store.tx.data(), store.ty.data(), store.tz.data()};
  const double* pf[6] = {pairs.fx.data(), pairs.fy.data(), pairs.fz.data(),
                         pairs.tx.data(), pairs.ty.data(), pairs.tz.data()};
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < n; ++p)
      for (double* c : f)
        c[p] = 0.0;
#pragma omp for schedule(static)
    for (std::ptrdiff_t m = 0; m < touching; ++m) {
      const std::uint32_t k = pairs.active[m], a = list.i[k], b = list.j[k];
      for (int c = 0; c < 6; ++c) {
        const double v = pf[c][m];
#pragma omp atomic
        f[c][a] += v;
        const double w = c < 3 ? -v : v; // forces are opposite, torques (equal radii) equal
#pragma omp atomic
        f[c][b] += w;
      }
    }
  }
}

void accumulatePrivate(const VerletList& list, const PairForceArrays& pairs, ParticleStore& store,
                       PrivateArrays& scratch) {
  const std::size_t n = store.size();
  const std::ptrdiff_t touching = static_cast<std::ptrdiff_t>(pairs.touchingPairs);
  const std::size_t threads = static_cast<std::size_t>(omp_get_max_threads());
  scratch.buffer.resize(threads * 6 * n);
  double* f[6] = {store.fx.data(), store.fy.data(), store.fz.data(),
                  store.tx.data(), store.ty.data(), store.tz.data()};
  const double* pf[6] = {pairs.fx.data(), pairs.fy.data(), pairs.fz.data(),
                         pairs.tx.data(), pairs.ty.data(), pairs.tz.data()};
#pragma omp parallel
  {
    const std::size_t tid = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
    double* mine = scratch.buffer.data() + tid * 6 * n;
    std::fill(mine, mine + 6 * n, 0.0);
#pragma omp for schedule(static)
    for (std::ptrdiff_t m = 0; m < touching; ++m) {
      const std::uint32_t k = pairs.active[m], a = list.i[k], b = list.j[k];
      for (std::size_t c = 0; c < 6; ++c) {
        const double v = pf[c][m];
        mine[c * n + a] += v;
        mine[c * n + b] += c < 3 ? -v : v;
      }
    }
#pragma omp for schedule(static)
    for (std::ptrdiff_t p = 0; p < static_cast<std::ptrdiff_t>(n); ++p)
      for (std::size_t c = 0; c < 6; ++c) {
        double s = 0.0;
        for (std::size_t t = 0; t < nt; ++t)
          s += scratch.buffer[t * 6 * n + c * n + static_cast<std::size_t>(p)];
        f[c][p] = s;
      }
  }
}

GatherIndex buildGatherIndex(const VerletList& list, std::size_t n) {
  GatherIndex g;
  const std::size_t pairs = list.size();
  g.firstBegin.assign(n + 1, 0);
  g.secondBegin.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs; ++k) {
    ++g.firstBegin[list.i[k] + 1];
    ++g.secondBegin[list.j[k] + 1];
  }
  for (std::size_t a = 0; a < n; ++a) {
    g.firstBegin[a + 1] += g.firstBegin[a];
    g.secondBegin[a + 1] += g.secondBegin[a];
  }
  // secondPairs holds both halves: first-member pairs, then second-member pairs.
  g.secondPairs.resize(2 * pairs);
  std::vector<std::uint32_t> f1(g.firstBegin.begin(), g.firstBegin.end() - 1);
  std::vector<std::uint32_t> f2(g.secondBegin.begin(), g.secondBegin.end() - 1);
  for (std::size_t k = 0; k < pairs; ++k) {
    g.secondPairs[f1[list.i[k]]++] = static_cast<std::uint32_t>(k);
    g.secondPairs[pairs + f2[list.j[k]]++] = static_cast<std::uint32_t>(k);
  }
  return g;
}

void accumulateGather(const VerletList& list, const GatherIndex& g, const PairForceArrays& pairs,
                      ParticleStore& store) {
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(store.size());
  const std::size_t half = list.size();
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t p = 0; p < n; ++p) {
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
    for (std::uint32_t m = g.firstBegin[p]; m < g.firstBegin[p + 1]; ++m) {
      const std::uint32_t k = g.secondPairs[m];
      if (pairs.flag[k] == 0)
        continue;
      const std::uint32_t e = pairs.position[k];
      fx += pairs.fx[e], fy += pairs.fy[e], fz += pairs.fz[e];
      tx += pairs.tx[e], ty += pairs.ty[e], tz += pairs.tz[e];
    }
    for (std::uint32_t m = g.secondBegin[p]; m < g.secondBegin[p + 1]; ++m) {
      const std::uint32_t k = g.secondPairs[half + m];
      if (pairs.flag[k] == 0)
        continue;
      const std::uint32_t e = pairs.position[k];
      fx -= pairs.fx[e], fy -= pairs.fy[e], fz -= pairs.fz[e];
      tx += pairs.tx[e], ty += pairs.ty[e], tz += pairs.tz[e];
    }
    store.fx[p] = fx, store.fy[p] = fy, store.fz[p] = fz;
    store.tx[p] = tx, store.ty[p] = ty, store.tz[p] = tz;
  }
}

} // namespace chute::bench
