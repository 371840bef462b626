#!/usr/bin/env bash
# The fuzz targets of tests/fuzz (libFuzzer with the address and undefined-behaviour
# sanitizers, clang++): builds them in build-fuzz, then runs each for SECONDS over a scratch copy
# of its seed corpus and kept crashes (nothing is written into the source tree). One line a
# target with its executions; fails if any target crashes, hangs, runs out of memory or does
# not build. A failing input is kept in build-fuzz/fuzz-artifacts/.
#
#   tools/run-fuzz.sh [SECONDS]      (default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "run-fuzz: expected SECONDS, a whole number >= 1, not '$seconds'" >&2
  exit 2
fi
build=build-fuzz
root=$PWD
mkdir -p "$build"

# The targets as tests/fuzz/CMakeLists.txt lists them ("name:SourceFuzz.cpp").
mapfile -t targets < <(sed -n 's/^[[:space:]]*\([a-z_]*\):[A-Za-z]*Fuzz\.cpp.*/\1/p' tests/fuzz/CMakeLists.txt)
if [ "${#targets[@]}" -eq 0 ]; then
  echo "run-fuzz: no targets found in tests/fuzz/CMakeLists.txt" >&2
  exit 1
fi

# clang++ without its own OpenMP header and runtime (libomp-14-dev replaced by another LLVM's
# libomp): take that LLVM's, as the library it installs is the same libomp.so.5 ABI.
omp=()
probe="$build/omp-probe"
if ! printf '#include <omp.h>\nint main() { return omp_get_max_threads() > 0 ? 0 : 1; }\n' |
    clang++ -fopenmp -x c++ - -o "$probe" 2>/dev/null; then
  header=$(ls /usr/lib/llvm-*/lib/clang/*/include/omp.h 2>/dev/null | sort -V | tail -n 1 || true)
  library=$(ls /usr/lib/llvm-*/lib/libomp.so 2>/dev/null | sort -V | tail -n 1 || true)
  if [ -z "$header" ] || [ -z "$library" ]; then
    echo "run-fuzz: clang++ -fopenmp does not build (install libomp-dev)" >&2
    exit 1
  fi
  mkdir -p "$build/omp-include"
  cp "$header" "$build/omp-include/omp.h"
  omp=("-DOpenMP_CXX_FLAGS=-fopenmp=libomp -isystem $root/$build/omp-include"
       -DOpenMP_CXX_LIB_NAMES=omp "-DOpenMP_omp_LIBRARY=$library")
  echo "run-fuzz: using the OpenMP of $(dirname "$library")"
fi
rm -f "$probe"
[ "${#omp[@]}" -gt 0 ] || rm -rf "$build/omp-include"

# OpenMP found afresh each time (-U): the compiler's own may have come back, or gone.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DCHUTE_FUZZ=ON -DCHUTE_BUILD_BENCH=OFF -U 'OpenMP_*' "${omp[@]}" > "$build/configure.log" ||
  { cat "$build/configure.log" >&2; echo "run-fuzz: configure failed" >&2; exit 1; }
# Only the fuzzers: neither chute, nor the test binaries, nor the uninstrumented libraries.
cmake --build "$build" -j2 --target "${targets[@]/#/chute_fuzz_}"

work=$(mktemp -d "${TMPDIR:-/tmp}/chute-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
artifacts="$build/fuzz-artifacts"
mkdir -p "$artifacts"
failed=0
for t in "${targets[@]}"; do
  corpus="$work/$t"
  mkdir -p "$corpus"
  for d in tests/fuzz/corpus/"$t" tests/fuzz/regressions/"$t"; do
    [ -d "$d" ] && find "$d" -maxdepth 1 -type f ! -name '.*' -exec cp {} "$corpus/" \;
  done
  log="$work/$t.log"
  status=OK
  # Without address randomisation (tools/norandom says why).
  OMP_NUM_THREADS=1 ASAN_OPTIONS=abort_on_error=1:detect_leaks=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    tools/norandom "$build/tests/fuzz/chute_fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
      -print_final_stats=1 -artifact_prefix="$root/$artifacts/$t-" "$corpus" > "$log" 2>&1 ||
    status=FAILED
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
  echo "run-fuzz: $t: ${execs:-?} executions in ${seconds} s, coverage ${cov:-?} edges: $status"
  if [ "$status" != OK ]; then
    failed=1
    tail -n 40 "$log" >&2
  fi
done
if [ "$failed" -ne 0 ]; then
  echo "run-fuzz: a target failed; its input is in $artifacts/" >&2
  exit 1
fi
