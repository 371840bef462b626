// Benchmarks of the full step and its parts (the pair kernel alone evaluates without summing) on
// the paper's flowing chute, with counters that compare across codes: particle-steps per second and
// ns per particle-step.
#include <benchmark/benchmark.h>

#include "AccumulationBaselines.hpp"
#include "BenchmarkStates.hpp"
#include "FlatKernel.hpp"
#include "kernels/ContactKernel.hpp"

#include <cmath>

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

// Tilings of the 20 x 10 d base: N = 8000, 64 000, 512 000 and 2 000 000 mobile spheres.
BENCHMARK(BM_FullStep)->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();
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

BENCHMARK_MAIN();
