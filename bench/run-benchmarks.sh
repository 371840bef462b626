#!/usr/bin/env bash
# Builds the benchmarks tuned for this CPU (CHUTE_NATIVE=ON, in build-native/) and runs them on
# 2 threads, writing Google Benchmark's JSON next to its console table.
# Usage: bench/run-benchmarks.sh [FILTER] [OUT.json]   e.g. bench/run-benchmarks.sh 'BM_FullStep/1/1'
set -euo pipefail
cd "$(dirname "$0")/.."
filter=${1:-.}
out=$(realpath -m "${2:-build-native/bench-results.json}")
cmake -S . -B build-native -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DCHUTE_NATIVE=ON -DCHUTE_BUILD_TESTS=OFF > /dev/null
cmake --build build-native -j2 --target chute_bench chute
# The flow state is generated once (about a minute) and cached beside the build.
cd build-native
OMP_NUM_THREADS=${OMP_NUM_THREADS:-2} ./bench/chute_bench --benchmark_filter="$filter" \
  --benchmark_out="$out" --benchmark_out_format=json
