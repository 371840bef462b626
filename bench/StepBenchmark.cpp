// Benchmarks of the full step and its parts (the pair kernel alone evaluates without summing) on
// the paper's flowing chute, with counters that compare across codes: particle-steps per second and
// ns per particle-step.
#include <benchmark/benchmark.h>

#include "AccumulationBaselines.hpp"
#include "BenchmarkStates.hpp"
#include "FlatKernel.hpp"
#include "kernels/ContactKernel.hpp"
#include "kernels/PairData.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

using namespace chute;

namespace {
void setCounters(benchmark::State& state, const Simulation& sim, std::int64_t stepsPerIter) {
  const double n = static_cast<double>(sim.particles().size());
  const double work = n * static_cast<double>(stepsPerIter);
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(work, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["ns_per_particle_step"] = benchmark::Counter(
      work * 1e-9, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  std::int64_t contacts = 0;
  for (double t : sim.history().touching)
    contacts += t > 0;
  state.counters["contacts_per_particle"] = static_cast<double>(contacts) / n;
  state.counters["list_pairs_per_particle"] = static_cast<double>(sim.pairs().size()) / n;
  state.counters["particles"] = n;
}

// Bytes held per particle by the store, the list, the history and the pair forces.
// Everything the step loop holds on the heap (capacities: store, cells, list with its build
// scratch, history, pair forces, history carry, rebuild origins), per sphere.
double bytesPerParticle(const Simulation& sim) {
  return static_cast<double>(sim.bytes()) / static_cast<double>(sim.particles().size());
}

// What the kernel benchmarks start from: the flowing state tiled tiles x tiles times, the law
// of a time step (so that the history is advanced and stored, as in a step; the working copy of
// the history drifts from iteration to iteration, which changes no cost), the setup-pass law
// (which leaves the history alone, for checks) and working copies of the particles and history.
struct KernelInputs {
  Simulation sim;
  ContactLaw law, setupLaw;
  ParticleStore store;
  ContactHistory history;
  PairForceArrays pairs;
  explicit KernelInputs(int tiles = 1)
      : sim(bench::tiledFlow(tiles, tiles)),
        law(ContactLaw::from(sim.params().contact, sim.params().dt)), setupLaw(law.setupPass()),
        store(sim.particles()), history(sim.history()) {}
  const PeriodicBox& box() const { return sim.params().box; }
};

// The full step on tiling range(0) x range(1) of the flow state, with the cells in `order`.
void fullStep(benchmark::State& state, CellOrder order) {
  Simulation sim = bench::tiledFlow(static_cast<int>(state.range(0)),
                                    static_cast<int>(state.range(1)), 1, order);
  const std::int64_t steps = 10;
  for (auto _ : state)
    sim.run(steps);
  setCounters(state, sim, steps);
  state.counters["bytes_per_particle"] = bytesPerParticle(sim);
}

void BM_FullStep(benchmark::State& state) {
  fullStep(state, CellOrder::Rows);
}

// The cells along the Morton curve instead of row by row (the default).
void BM_FullStepMortonOrder(benchmark::State& state) {
  fullStep(state, CellOrder::Morton);
}

// The larger tilings, N = 64 000, 512 000 and 2 000 000, a few iterations each.
void largerTilings(benchmark::internal::Benchmark* b) {
  b->Args({4, 2})->Args({8, 8})->Args({25, 10})->Unit(benchmark::kMillisecond)->UseRealTime();
  b->Iterations(3);
}

// The full step at N = 8000 with the reorder at every k-th rebuild only; k = range(0).
// Runs long enough (2000 steps) to cross several rebuilds.
void BM_FullStepReorderEvery(benchmark::State& state) {
  Simulation sim = bench::tiledFlow(1, 1, static_cast<int>(state.range(0)));
  const std::int64_t steps = 2000;
  for (auto _ : state)
    sim.run(steps);
  setCounters(state, sim, steps);
}

void BM_PairKernel(benchmark::State& state) {
  KernelInputs in;
  bench::FlatScratch flat;
  for (auto _ : state) {
    bench::computePairForces(in.law, in.store, in.box(), in.sim.pairs(), in.history, in.pairs,
                             flat);
    benchmark::DoNotOptimize(in.pairs.fx.data());
  }
  setCounters(state, in.sim, 1);
}

// The contact kernel with the law in double (production) and in float (the mixed-precision study).
void BM_ContactForcesPrecision(benchmark::State& state) {
  const bool single = state.range(0) != 0;
  KernelInputs in;
  for (auto _ : state) {
    in.pairs.resize(in.sim.pairs().size());
    if (single)
      blockedContactForces<float>(in.law, in.store, in.box(), in.sim.pairs(), in.history, in.pairs,
                                  nullptr);
    else
      blockedContactForces<double>(in.law, in.store, in.box(), in.sim.pairs(), in.history, in.pairs,
                                   nullptr);
    benchmark::DoNotOptimize(in.store.fx.data());
  }
  setCounters(state, in.sim, 1);
}

// The contact forces summed onto particles: the production kernel (block-owned sum) and the
// baselines it must beat, each the same law and compaction followed by another way of summing.
// range(1) tiles the N = 8000 flow range(1) x range(1) times across the base (1: N = 8000,
// 8: N = 512 000).
enum class Accumulation { Owned, Atomic, ThreadPrivate, Gather };

void BM_ContactForces(benchmark::State& state) {
  const auto kind = static_cast<Accumulation>(state.range(0));
  KernelInputs in(static_cast<int>(state.range(1)));
  const VerletList& list = in.sim.pairs();
  bench::PrivateArrays scratch;
  bench::FlatScratch flat;
  const bench::GatherIndex index = bench::buildGatherIndex(list, in.store.size());
  const auto sum = [&](const ContactLaw& law, ContactHistory& history) {
    if (kind == Accumulation::Owned) {
      computeContactForces(ContactKernel::Blocked, law, in.store, in.box(), list, history,
                           in.pairs);
    } else {
      bench::computePairForces(law, in.store, in.box(), list, history, in.pairs, flat);
      if (kind == Accumulation::Atomic)
        bench::accumulateAtomic(list, in.pairs, in.store);
      else if (kind == Accumulation::ThreadPrivate)
        bench::accumulatePrivate(list, in.pairs, in.store, scratch);
      else
        bench::accumulateGather(list, index, in.pairs, in.store);
    }
  };
  for (auto _ : state) {
    sum(in.law, in.history);
    benchmark::DoNotOptimize(in.store.fx.data());
  }
  // Every variant must give the production kernel's forces (up to summation order), from the
  // same history.
  ContactHistory h0 = in.sim.history(), h1 = in.sim.history();
  sum(in.setupLaw, h0);
  ParticleStore expected = in.sim.particles();
  PairForceArrays scratchPairs;
  computeContactForces(ContactKernel::Blocked, in.setupLaw, expected, in.box(), list, h1,
                       scratchPairs);
  double worst = 0.0;
  for (std::size_t k = 0; k < in.store.size(); ++k)
    worst = std::max({worst, std::abs(in.store.fx[k] - expected.fx[k]),
                      std::abs(in.store.tz[k] - expected.tz[k])});
  if (worst > 1e-9)
    state.SkipWithError("accumulation variant disagrees with the production sum");
  setCounters(state, in.sim, 1);
  state.counters["cross_pair_fraction"] =
      static_cast<double>(list.crossPairs.size()) / static_cast<double>(list.size());
}

void BM_NeighbourBuild(benchmark::State& state) {
  KernelInputs in(static_cast<int>(state.range(0)));
  const double cutoff = 1.0 + in.sim.params().skin;
  CellList cells(CellOrder::Rows);
  cells.sortAndBin(in.store, in.box(), cutoff);
  VerletList list;
  for (auto _ : state) {
    list.build(in.store, in.box(), cells, cutoff);
    benchmark::DoNotOptimize(list.j.data());
  }
  setCounters(state, in.sim, 1);
}

// Each iteration reorders the store as a rebuild finds it: sorted in `order` at the last rebuild,
// moved since. (Sorting the same store again would time an already sorted one.)
void reorder(benchmark::State& state, CellOrder order) {
  const Simulation sim = bench::tiledFlow(1, 1, 1, order);
  const ParticleStore moved = sim.particles();
  ParticleStore store;
  CellList cells(order);
  for (auto _ : state) {
    state.PauseTiming();
    store = moved;
    state.ResumeTiming();
    cells.sortAndBin(store, sim.params().box, 1.0 + sim.params().skin);
    benchmark::DoNotOptimize(store.x.data());
  }
  setCounters(state, sim, 1);
}

// The reorder in the default row order, and along the Morton curve.
void BM_Reorder(benchmark::State& state) {
  reorder(state, CellOrder::Rows);
}
void BM_MortonReorder(benchmark::State& state) {
  reorder(state, CellOrder::Morton);
}
} // namespace

// Tilings of the 20 x 10 d base: N = 8000, 16 000 (both under the records' limit), 64 000 (over
// it), 512 000 and 2 000 000 mobile spheres.
BENCHMARK(BM_FullStep)->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FullStep)->Args({2, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FullStep)->Apply(largerTilings);
BENCHMARK(BM_FullStepMortonOrder)->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FullStepMortonOrder)->Apply(largerTilings);
BENCHMARK(BM_FullStepReorderEvery)
    ->Arg(1)
    ->Arg(4)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(2);
BENCHMARK(BM_PairKernel)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_ContactForces)
    ->ArgNames({"owned0_atomic1_private2_gather3", "tiles"})
    ->ArgsProduct({{0, 1, 2, 3}, {1, 8}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_ContactForcesPrecision)
    ->ArgName("float_law")
    ->DenseRange(0, 1)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_NeighbourBuild)
    ->ArgName("tiles")
    ->Arg(1)
    ->Arg(8)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_Reorder)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_MortonReorder)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The contact kernel's parts alone, on one thread, over the whole list of the N = 8000 flow (8251
// spheres with the bed), or of that flow tiled, as one block: 0 the touching test, 1 the test and
// the compaction, 2 the law through the pair indices (as the production kernel loads its inputs), 3
// all three, 4 the law on inputs already staged in unit-stride arrays (the cost of its arithmetic
// alone: no loads through indices), 5 the in-order sum onto particles (push: pair by pair), 6 the
// same sum pulled sphere by sphere (same bits, checked; slower, docs/performance.md). The law runs
// as the set-up pass, which leaves the history as it is, so every iteration does the same work.
// ns_per_touching divides by the touching pairs: the cost model of docs/performance.md.
enum class KernelPart {
  Touching,
  Compaction,
  Law,
  TestCompactLaw,
  LawOnStagedInputs,
  Sum,
  PullSum
};

void BM_KernelParts(benchmark::State& state) {
  const auto part = static_cast<KernelPart>(state.range(0));
  KernelInputs in(static_cast<int>(state.range(1)));
  const VerletList& list = in.sim.pairs();
  in.pairs.resize(list.size());
  const std::ptrdiff_t np = static_cast<std::ptrdiff_t>(list.size());
  const PairData d = pairData(in.setupLaw, in.store, in.box(), list, in.history, in.pairs);
  std::uint32_t* flag = in.pairs.flag.data();
  std::uint32_t* active = in.pairs.active.data();
  std::uint32_t* position = in.pairs.position.data();
  markTouching(d, flag, 0, np);
  const std::ptrdiff_t count = compactTouching(d, flag, 0, np, active, position, 0);

  // The law's inputs and history of every touching pair, in touching order (only for the part
  // that reads them: at N = 2.1 million they take half a gigabyte).
  const bool staged = part == KernelPart::LawOnStagedInputs;
  std::vector<AlignedVector<double>> c(
      16, AlignedVector<double>(staged ? static_cast<std::size_t>(count) : 0));
  for (std::ptrdiff_t m = 0; staged && m < count; ++m) {
    const std::uint32_t k = active[m];
    const ContactInput u = d.input(list.i[k], list.j[k]);
    const double v[16] = {u.dx,
                          u.dy,
                          u.dz,
                          u.vx,
                          u.vy,
                          u.vz,
                          u.wix,
                          u.wiy,
                          u.wiz,
                          u.wjx,
                          u.wjy,
                          u.wjz,
                          u.meff,
                          in.history.sx[k],
                          in.history.sy[k],
                          in.history.sz[k]};
    for (int q = 0; q < 16; ++q)
      c[static_cast<std::size_t>(q)][static_cast<std::size_t>(m)] = v[q];
  }
  const double* s[16];
  for (int q = 0; q < 16; ++q)
    s[q] = c[static_cast<std::size_t>(q)].data();

  // The pull sum's index, built at a rebuild: each sphere's pairs as second member, ascending.
  const auto ns = static_cast<std::ptrdiff_t>(in.store.size());
  std::vector<std::uint32_t> secondBegin(static_cast<std::size_t>(ns) + 1, 0), second(list.size());
  for (std::ptrdiff_t k = 0; k < np; ++k)
    ++secondBegin[list.j[static_cast<std::size_t>(k)] + 1];
  for (std::ptrdiff_t q = 0; q < ns; ++q)
    secondBegin[q + 1] += secondBegin[q];
  {
    std::vector<std::uint32_t> fill(secondBegin.begin(), secondBegin.end() - 1);
    for (std::ptrdiff_t k = 0; k < np; ++k)
      second[fill[list.j[static_cast<std::size_t>(k)]]++] = static_cast<std::uint32_t>(k);
  }
  const std::uint32_t* firstBegin = list.firstBegin.data();

  double *fx = in.store.fx.data(), *fy = in.store.fy.data(), *fz = in.store.fz.data();
  double *tx = in.store.tx.data(), *ty = in.store.ty.data(), *tz = in.store.tz.data();
  double *ofx = in.pairs.fx.data(), *ofy = in.pairs.fy.data(), *ofz = in.pairs.fz.data();
  double *otx = in.pairs.tx.data(), *oty = in.pairs.ty.data(), *otz = in.pairs.tz.data();
  const std::uint32_t *pi = list.i.data(), *pj = list.j.data();
  // The in-order sum of the production kernel, pair by pair onto both members.
  const auto pushSum = [&] {
    for (std::ptrdiff_t m = 0; m < count; ++m) {
      const std::uint32_t k = active[m], a = pi[k], b = pj[k];
      fx[a] += ofx[m], fy[a] += ofy[m], fz[a] += ofz[m];
      tx[a] += otx[m], ty[a] += oty[m], tz[a] += otz[m];
      fx[b] -= ofx[m], fy[b] -= ofy[m], fz[b] -= ofz[m];
      tx[b] += otx[m], ty[b] += oty[m], tz[b] += otz[m];
    }
  };
  // Each sphere's terms in the push sum's order: its pairs as second member (whose first
  // members precede it), then as first member, a contiguous run of the compact list. Pairs
  // that do not touch add an exact nothing (-0 to a sum, +0 from a difference).
  const auto pullSum = [&] {
    for (std::ptrdiff_t q = 0; q < ns; ++q) {
      double ax = 0.0, ay = 0.0, az = 0.0, bx = 0.0, by = 0.0, bz = 0.0;
      for (std::uint32_t t = secondBegin[q]; t < secondBegin[q + 1]; ++t) {
        const std::uint32_t k = second[t], m = position[k];
        const bool f = flag[k] != 0;
        ax -= f ? ofx[m] : 0.0, ay -= f ? ofy[m] : 0.0, az -= f ? ofz[m] : 0.0;
        bx += f ? otx[m] : -0.0, by += f ? oty[m] : -0.0, bz += f ? otz[m] : -0.0;
      }
      const std::uint32_t k0 = firstBegin[q], k1 = firstBegin[q + 1];
      const std::uint32_t m1 = k1 < np ? position[k1] : static_cast<std::uint32_t>(count);
      for (std::uint32_t m = k0 < np ? position[k0] : m1; m < m1; ++m) {
        ax += ofx[m], ay += ofy[m], az += ofz[m];
        bx += otx[m], by += oty[m], bz += otz[m];
      }
      fx[q] = ax, fy[q] = ay, fz[q] = az, tx[q] = bx, ty[q] = by, tz[q] = bz;
    }
  };
  if (part == KernelPart::PullSum) {
    // The pull sum must give the push sum's bits: both from zero, compared.
    for (std::ptrdiff_t m = 0; m < count; ++m)
      d.template evaluate<double, false>(m);
    for (double* f : {fx, fy, fz, tx, ty, tz})
      std::fill(f, f + ns, 0.0);
    pushSum();
    const std::vector<double> push[6] = {{fx, fx + ns}, {fy, fy + ns}, {fz, fz + ns},
                                         {tx, tx + ns}, {ty, ty + ns}, {tz, tz + ns}};
    pullSum();
    const double* pulled[6] = {fx, fy, fz, tx, ty, tz};
    for (int col = 0; col < 6; ++col)
      if (std::memcmp(push[col].data(), pulled[col],
                      sizeof(double) * static_cast<std::size_t>(ns))) {
        state.SkipWithError("the pull sum differs from the push sum");
        return;
      }
  }
  for (auto _ : state) {
    switch (part) {
    case KernelPart::Touching:
      markTouching(d, flag, 0, np);
      break;
    case KernelPart::Compaction:
    case KernelPart::TestCompactLaw:
      markTouching(d, flag, 0, np);
      compactTouching(d, flag, 0, np, active, position, 0);
      if (part == KernelPart::Compaction)
        break;
      [[fallthrough]];
    case KernelPart::Law:
#pragma omp simd
      for (std::ptrdiff_t m = 0; m < count; ++m)
        d.template evaluate<double, false>(m);
      break;
    case KernelPart::LawOnStagedInputs:
#pragma omp simd
      for (std::ptrdiff_t m = 0; m < count; ++m) {
        const ContactInput ci{s[0][m], s[1][m], s[2][m], s[3][m],  s[4][m],  s[5][m], s[6][m],
                              s[7][m], s[8][m], s[9][m], s[10][m], s[11][m], s[12][m]};
        ContactOutput o;
        ContactState next;
        contactForce<double>(d.law, ci, s[13][m], s[14][m], s[15][m], o, next);
        ofx[m] = o.fx, ofy[m] = o.fy, ofz[m] = o.fz, otx[m] = o.tx, oty[m] = o.ty, otz[m] = o.tz;
      }
      break;
    case KernelPart::PullSum:
      pullSum();
      break;
    case KernelPart::Sum:
      pushSum();
      break;
    }
    benchmark::DoNotOptimize(ofx);
    benchmark::DoNotOptimize(fx);
    benchmark::DoNotOptimize(flag);
  }
  state.counters["touching_pairs"] = static_cast<double>(count);
  state.counters["list_pairs"] = static_cast<double>(np);
  state.counters["ns_per_touching"] = benchmark::Counter(
      static_cast<double>(count) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// tiles 16: the same flow tiled 16 x 16 times (N = 2.1 million), where the parts' data no longer
// fit in the caches.
BENCHMARK(BM_KernelParts)
    ->ArgNames({"touch0_compact1_law2_all3_staged4_sum5_pull6", "tiles"})
    ->ArgsProduct({{0, 1, 2, 3, 4, 5, 6}, {1, 16}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

BENCHMARK_MAIN();
