// The machine's memory bandwidth, for the cost model of the step at large N: a STREAM-style
// triad and a read-only sum over arrays far larger than the caches, shared between the threads
// as the step loop shares its passes (threadShare, one parallel region a pass).
#include <benchmark/benchmark.h>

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
} // namespace

// 2^25 doubles (256 MiB an array) is far beyond any cache; 2^14 (128 KiB an array, 384 KiB for
// the triad's three) stays in a 1 MiB L2.
BENCHMARK(BM_StreamTriad)->Arg(14)->Arg(25)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_StreamRead)->Arg(14)->Arg(25)->Unit(benchmark::kMillisecond)->UseRealTime();
