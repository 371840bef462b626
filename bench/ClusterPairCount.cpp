// How full a GROMACS nbnxm-style cluster-pair list would be on the paper's flow: counts, not
// times. A cluster kernel runs the law (or the touching test) on every lane of every cluster pair
// whose bounding boxes lie within the list's reach, so its cost scales with the lanes, chute's
// with the list or touching pairs; the ratio decides the design (docs/performance.md).
#include <benchmark/benchmark.h>

#include "BenchmarkStates.hpp"
#include "model/Units.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <vector>

using namespace chute;

namespace {

struct Box {
  double lo[3], hi[3];
  bool mobile = false;
};

// Clusters of `size` spheres: consecutive in the store's order (chute's cell order), or as
// nbnxm forms them, sorted by height within square columns whose side makes a cluster about as
// tall as wide at the pile's density (the whole box's mean, an upper bound on the side).
std::vector<std::vector<std::size_t>> clusters(const ParticleStore& s, const PeriodicBox& box,
                                               std::size_t size, bool columns) {
  const std::size_t n = s.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (columns) {
    const double zmin = *std::min_element(s.z.begin(), s.z.end());
    const double zmax = *std::max_element(s.z.begin(), s.z.end());
    const double density = static_cast<double>(n) / (box.lx * box.ly * (zmax - zmin + kDiameter));
    const double side = std::cbrt(static_cast<double>(size) / density);
    const int cx = std::max(1, static_cast<int>(box.lx / side)),
              cy = std::max(1, static_cast<int>(box.ly / side));
    auto column = [&](std::size_t p) {
      const int ix = std::min(cx - 1, static_cast<int>(box.foldX(s.x[p]) / box.lx * cx));
      const int iy = std::min(cy - 1, static_cast<int>(box.foldY(s.y[p]) / box.ly * cy));
      return iy * cx + ix;
    };
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const int ca = column(a), cb = column(b);
      return ca != cb ? ca < cb : s.z[a] < s.z[b];
    });
    // Each column's spheres in runs of `size`; a column's last cluster may be short.
    std::vector<std::vector<std::size_t>> out;
    for (std::size_t k = 0; k < n; ++k) {
      if (k == 0 || column(order[k]) != column(order[k - 1]) || out.back().size() == size)
        out.emplace_back();
      out.back().push_back(order[k]);
    }
    return out;
  }
  std::vector<std::vector<std::size_t>> out;
  for (std::size_t k = 0; k < n; k += size)
    out.emplace_back(order.begin() + static_cast<std::ptrdiff_t>(k),
                     order.begin() + static_cast<std::ptrdiff_t>(std::min(n, k + size)));
  return out;
}

// Gap between two intervals along a periodic axis of length l (0 if they overlap).
double gap(double alo, double ahi, double blo, double bhi, double l) {
  const double ca = 0.5 * (alo + ahi), cb = 0.5 * (blo + bhi);
  double dc = std::fabs(ca - cb);
  if (l > 0.0)
    dc = std::min(dc, l - dc); // centres are folded: dc < l
  return std::max(0.0, dc - 0.5 * (ahi - alo) - 0.5 * (bhi - blo));
}

// range(0): spheres per cluster; range(1): 0 clusters in store order, 1 nbnxm columns.
void BM_ClusterPairOccupancy(benchmark::State& state) {
  const Simulation sim = bench::tiledFlow(1, 1);
  const ParticleStore& s = sim.particles();
  const PeriodicBox& box = sim.params().box;
  const auto size = static_cast<std::size_t>(state.range(0));
  const bool columns = state.range(1) != 0;
  const double reach = kDiameter + sim.params().skin;
  double clusterPairs = 0, lanes = 0, inReach = 0, touching = 0;
  std::size_t count = 0;
  for (auto _ : state) {
    const auto cl = clusters(s, box, size, columns);
    count = cl.size();
    std::vector<Box> boxes(cl.size());
    for (std::size_t c = 0; c < cl.size(); ++c) {
      Box& b = boxes[c];
      std::fill(b.lo, b.lo + 3, HUGE_VAL);
      std::fill(b.hi, b.hi + 3, -HUGE_VAL);
      for (std::size_t p : cl[c]) {
        const double v[3] = {box.foldX(s.x[p]), box.foldY(s.y[p]), s.z[p]};
        for (int a = 0; a < 3; ++a)
          b.lo[a] = std::min(b.lo[a], v[a]), b.hi[a] = std::max(b.hi[a], v[a]);
        b.mobile = b.mobile || s.isMobile(p);
      }
    }
    clusterPairs = lanes = inReach = touching = 0;
    const double len[3] = {box.lx, box.ly, 0.0};
    for (std::size_t I = 0; I < cl.size(); ++I)
      for (std::size_t J = I; J < cl.size(); ++J) {
        if (!boxes[I].mobile && !boxes[J].mobile)
          continue;
        double g2 = 0.0;
        for (int a = 0; a < 3; ++a) {
          const double g =
              gap(boxes[I].lo[a], boxes[I].hi[a], boxes[J].lo[a], boxes[J].hi[a], len[a]);
          g2 += g * g;
        }
        if (g2 >= reach * reach)
          continue;
        clusterPairs += 1;
        lanes += static_cast<double>(cl[I].size() * cl[J].size()); // full lanes, masked inside
        for (std::size_t a : cl[I])
          for (std::size_t b : cl[J]) {
            if ((I == J && b <= a) || (!s.isMobile(a) && !s.isMobile(b)))
              continue;
            const double dx = box.wrapDx(box.foldX(s.x[a]) - box.foldX(s.x[b]));
            const double dy = box.wrapDy(box.foldY(s.y[a]) - box.foldY(s.y[b]));
            const double dz = s.z[a] - s.z[b];
            const double r2 = dx * dx + dy * dy + dz * dz;
            inReach += r2 < reach * reach;
            touching += r2 < kDiameter * kDiameter;
          }
      }
  }
  const double n = static_cast<double>(s.size());
  state.SetLabel("counts only; the time is of this naive count");
  state.counters["spheres"] = n;
  state.counters["clusters"] = static_cast<double>(count);
  state.counters["cluster_pairs_per_sphere"] = clusterPairs / n;
  state.counters["lanes_per_sphere"] = lanes / n;
  state.counters["list_pairs_per_sphere"] = inReach / n;
  state.counters["touching_per_sphere"] = touching / n;
  state.counters["lanes_per_list_pair"] = lanes / inReach;
  state.counters["lanes_per_touching"] = lanes / touching;
}
BENCHMARK(BM_ClusterPairOccupancy)
    ->ArgsProduct({{4, 8}, {0, 1}})
    ->ArgNames({"spheres", "nbnxm_columns"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

} // namespace
