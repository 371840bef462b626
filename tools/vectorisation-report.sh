#!/usr/bin/env bash
# Shows which loops of the contact kernel clang vectorises, and at what width: compiles
# kernels/BlockedKernel.cpp with the build's flags plus -Rpass=loop-vectorize and prints the remarks.
# Usage: tools/vectorisation-report.sh [--native]   (--native: -march=native, and -mno-avx512f on
# x86-64, as -DCHUTE_NATIVE=ON builds the benchmarks)
set -euo pipefail
cd "$(dirname "$0")/.."
arch=()
if [ "${1:-}" = "--native" ]; then
  arch=(-march=native)
  [ "$(uname -m)" = x86_64 ] && arch+=(-mno-avx512f) # as CMakeLists.txt does on x86-64
fi
includes=$(pkg-config --cflags fmt 2>/dev/null || true)
clang++ -std=c++20 -O3 -fno-math-errno -ffp-contract=off -fopenmp "${arch[@]}" -I. -Isrc $includes \
  -c kernels/BlockedKernel.cpp -o /dev/null -Rpass=loop-vectorize -Rpass-missed=loop-vectorize 2>&1 |
  grep -E "kernels/.*remark" | sed -E 's#^.*/(kernels/[^:]+:[0-9]+):[0-9]+: remark: #\1  #' | sort -u
