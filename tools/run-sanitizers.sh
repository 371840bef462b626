#!/usr/bin/env bash
# The test suite under the sanitizers (clang++): address + undefined behaviour over the default
# suite, then the thread sanitizer over the tests that run OpenMP regions, with LLVM's Archer so
# that TSan understands OpenMP's synchronisation. Each build lives in its own folder.
#
#   tools/run-sanitizers.sh [asan|tsan|all]     (default all)
set -euo pipefail
cd "$(dirname "$0")/.."
which="${1:-all}"
case "$which" in asan|tsan|all) ;; *) echo "run-sanitizers: expected asan, tsan or all, not '$which'" >&2; exit 2 ;; esac

configure() { # folder, sanitizer flags
  cmake -S . -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
    -DCHUTE_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS="$2 -fno-omit-frame-pointer -Wno-pass-failed" \
    -DCMAKE_EXE_LINKER_FLAGS="$2" > /dev/null
  cmake --build "$1" -j2
}

if [ "$which" != tsan ]; then
  # Every report is an error: the process stops at the first (no recovery). The one suppression
  # is libomp's own leak (tools/lsan.supp). Run without address randomisation (tools/norandom
  # says why). Left out, for CI's time: the quick sweep, the kill
  # matrix and the branch-sweep kill tests, whose code paths the Resume, TiltProtocol,
  # GracefulStop and other BranchSweep tests run too.
  configure build-asan "-fsanitize=address,undefined -fno-sanitize-recover=all"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 \
  LSAN_OPTIONS=suppressions="$PWD/tools/lsan.supp":print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    tools/norandom ctest --test-dir build-asan --output-on-failure -LE 'long|python' \
      -E 'QuickSweep|KillMatrix|BranchSweep\.(AKilled|ASweepKilled|TheStiffPoint|AStiffPoint)|Resume\.AKillDuring'
fi

if [ "$which" != asan ]; then
  archer=/usr/lib/llvm-14/lib/libarcher.so
  [ -f "$archer" ] || { echo "run-sanitizers: $archer not found (Debian package libomp-14-dev)" >&2; exit 1; }
  configure build-tsan "-fsanitize=thread"
  # Archer's TSan annotations of OpenMP barriers, tasks and reductions; ignore_noninstrumented
  # leaves libomp's own (uninstrumented) internals out of the race detection.
  OMP_TOOL_LIBRARIES="$archer" OMP_NUM_THREADS=2 ARCHER_OPTIONS=verbose=0 \
  TSAN_OPTIONS=halt_on_error=1:ignore_noninstrumented_modules=1 \
    tools/norandom ctest --test-dir build-tsan --output-on-failure \
      -R '^(Determinism|Kernels/EveryKernel|ContactKernel|ReferenceKernel|NeighbourList|ThreadShare|Conservation|Checkpoint)\.'
fi
echo "run-sanitizers: $which clean"
