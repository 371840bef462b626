#!/usr/bin/env bash
# Shows that tools/perf-gate.sh catches a slower kernel: builds chute with CHUTE_SLOW_PAIR_KERNEL
# (an extra read-only pass over the pairs) and expects the gate to fail on it.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=build-slow-kernel
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DCHUTE_BUILD_TESTS=OFF -DCHUTE_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS=-DCHUTE_SLOW_PAIR_KERNEL > /dev/null
cmake --build "$dir" -j2 --target chute > /dev/null
if bash tools/perf-gate.sh "$dir/chute"; then
  echo "perf gate selftest: FAILED: the gate passed a deliberately slowed kernel"
  exit 1
fi
echo "perf gate selftest: passed (the gate rejected the slowed kernel)"
