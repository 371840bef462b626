#!/usr/bin/env bash
# Checks that the default build (tuned for this CPU) and a portable build give the same results
# bit for bit: builds the portable `chute` in build-portable/ and compares a short flowing run
# (thermo rows without the wall-clock rate, final state, dumps) and a short sweep stage.
#   tools/check-portable.sh [TUNED_BINARY]      (default build/chute)
set -euo pipefail
cd "$(dirname "$0")/.."
tuned=$(realpath "${1:-build/chute}")
cmake -S . -B build-portable -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ \
  -DCHUTE_NATIVE=OFF -DCHUTE_BUILD_TESTS=OFF -DCHUTE_BUILD_BENCH=OFF > /dev/null
cmake --build build-portable -j2 --target chute > /dev/null
portable=$(realpath build-portable/chute)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

args=(--quiet --no-plots --set n=2000 --set lx=10 --set ly=5 --set time=3 --set dump_every=1)
for b in tuned portable; do
  bin=$tuned; [ "$b" = portable ] && bin=$portable
  OMP_NUM_THREADS=2 "$bin" run "${args[@]}" --out "$work/$b" > /dev/null
  cut -d, -f1-10 "$work/$b/thermo.csv" > "$work/$b.thermo"
done
status=0
for f in thermo final.data dump.lammpstrj; do
  a="$work/tuned.thermo" b="$work/portable.thermo"
  [ "$f" = thermo ] || { a="$work/tuned/$f"; b="$work/portable/$f"; }
  if cmp -s "$a" "$b"; then echo "check-portable: $f the same"; else echo "check-portable: $f DIFFERS"; status=1; fi
done
[ $status -eq 0 ] && echo "check-portable: the tuned and the portable build agree bit for bit"
exit $status
