// The machine's limits, for the cost model of the step: memory bandwidth (a STREAM-style triad
// and a read-only sum over arrays far larger than the caches, shared between the threads as the
// step loop shares its passes) and the arithmetic of one core (the clock, and the throughput of
// the 4-double vector multiplies, adds, square roots and divisions the contact law is made of).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "parallel/ThreadShare.hpp"
#include "particles/AlignedVector.hpp"

using namespace chute;

namespace {
// range(0): elements per array, as a power of two.
std::ptrdiff_t elements(const benchmark::State& state) {
  return std::ptrdiff_t{1} << state.range(0);
}

// a = b + s c: 16 bytes read and 8 written an element (and, on most CPUs, 8 more read for the
// write-allocate of a, which the counter leaves out, as STREAM does).
void BM_StreamTriad(benchmark::State& state) {
  const std::ptrdiff_t n = elements(state);
  AlignedVector<double> a(static_cast<std::size_t>(n), 0.0), b(static_cast<std::size_t>(n), 1.0),
      c(static_cast<std::size_t>(n), 2.0);
  double *pa = a.data(), *pb = b.data(), *pc = c.data();
  for (auto _ : state) {
#pragma omp parallel
    {
      const IndexRange share = threadShare(n);
#pragma omp simd
      for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
        pa[k] = pb[k] + 0.5 * pc[k];
    }
    benchmark::DoNotOptimize(pa);
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(state.iterations() * n * 24);
}

// sum += b: 8 bytes read an element, the step's most common access (positions, velocities,
// history read through a pass).
void BM_StreamRead(benchmark::State& state) {
  const std::ptrdiff_t n = elements(state);
  AlignedVector<double> b(static_cast<std::size_t>(n), 1.0);
  const double* pb = b.data();
  for (auto _ : state) {
    double total = 0.0;
#pragma omp parallel reduction(+ : total)
    {
      const IndexRange share = threadShare(n);
      double sum =
          0.0; // a SIMD reduction: as many partial sums as lanes, so loads, not adds, bound it
#pragma omp simd reduction(+ : sum)
      for (std::ptrdiff_t k = share.begin; k < share.end; ++k)
        sum += pb[k];
      total += sum;
    }
    benchmark::DoNotOptimize(total);
  }
  state.SetBytesProcessed(state.iterations() * n * 8);
}
// One core's clock: a chain of dependent integer adds, one cycle each on the AMD cores measured
// (Zen 5). Counter: adds, so cycles, per ns (GHz), over CPU time.
void BM_ClockFromAddChain(benchmark::State& state) {
#if defined(__x86_64__)
  constexpr std::int64_t kChain = 1 << 20;
  for (auto _ : state) {
    std::int64_t x = 0;
    for (std::int64_t k = 0; k < kChain; k += 8)
      asm volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
                   "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
                   : "+r"(x));
    benchmark::DoNotOptimize(x);
  }
  state.counters["GHz"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * kChain * 1e-9, benchmark::Counter::kIsRate);
#else
  state.SkipWithError("x86-64 only");
#endif
}

// Throughput of one kind of 4-double vector operation on one core: 12 independent chains, more
// than any operation's latency over its throughput, so the units, not the chains, bound it, and
// few enough to stay in AVX2's 16 vector registers with the operand.
// range(0): 0 multiply, 1 add, 2 square root, 3 division. Counter: vector operations per ns.
using Vec4 = double __attribute__((vector_size(32)));
void BM_VectorOpThroughput(benchmark::State& state) {
  constexpr int kChains = 12, kRounds = 1 << 12;
  const int op = static_cast<int>(state.range(0));
  Vec4 v[kChains];
  for (int c = 0; c < kChains; ++c)
    v[c] = Vec4{1.0 + c * 1e-3, 1.1, 1.2, 1.3};
  // Operands that keep every value near 1 and never denormal: x * (1 - 1e-9), x + 1e-9,
  // sqrt(x + 1) (which settles at the golden ratio, a full mantissa, where sqrt(x) would settle
  // at exactly 1, an operand a divider may finish early), 1.000000001 / x (alternates near 1).
  // Clang keeps the sqrt chains in memory, a load and a store around each square root; with 12
  // chains the square roots' throughput still bounds them, not that latency.
  Vec4 k = op == 0   ? Vec4{1 - 1e-9, 1 - 1e-9, 1 - 1e-9, 1 - 1e-9}
           : op == 1 ? Vec4{1e-9, 1e-9, 1e-9, 1e-9}
                     : Vec4{1.000000001, 1.000000001, 1.000000001, 1.000000001};
  benchmark::DoNotOptimize(k);
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      if (op == 0)
        for (int c = 0; c < kChains; ++c)
          v[c] = v[c] * k;
      else if (op == 1)
        for (int c = 0; c < kChains; ++c)
          v[c] = v[c] + k;
      else if (op == 2)
        for (int c = 0; c < kChains; ++c)
          v[c] = Vec4{std::sqrt(v[c][0] + 1.0), std::sqrt(v[c][1] + 1.0), std::sqrt(v[c][2] + 1.0),
                      std::sqrt(v[c][3] + 1.0)};
      else
        for (int c = 0; c < kChains; ++c)
          v[c] = k / v[c];
    }
    // Once a pass, not a round: kept in registers in between (without -ffast-math the compiler
    // must still do every operation, in order, on each chain).
    for (int c = 0; c < kChains; ++c)
      benchmark::DoNotOptimize(v[c]);
  }
  state.counters["vector_ops_per_ns"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * kRounds * kChains * 1e-9,
                         benchmark::Counter::kIsRate);
  static const char* const names[] = {"multiply", "add", "sqrt", "divide"};
  state.SetLabel(names[op]);
}
} // namespace

// 2^25 doubles (256 MiB an array) is far beyond any cache; 2^14 (128 KiB an array, 384 KiB for
// the triad's three) stays in a 1 MiB L2.
BENCHMARK(BM_StreamTriad)->Arg(14)->Arg(25)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StreamRead)->Arg(14)->Arg(25)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ClockFromAddChain)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_VectorOpThroughput)->DenseRange(0, 3)->Unit(benchmark::kMicrosecond);
