#!/usr/bin/env bash
# Side-by-side throughput of chute and LAMMPS (pair gran/hertz/history) on the paper's N = 8000
# chute flowing at 24 degrees, from the same exported state, same skin and rebuild rule, run
# alternately in one invocation. Prints particle-steps per second and the ratios.
# Usage: bench/peer-lammps.sh [CHUTE_BINARY[,CHUTE_BINARY...]] [STEPS] [ROUNDS] [soft|stiff]
# With several binaries (e.g. build/chute,build-portable/chute) each is run in every round, in
# turn with LAMMPS, and gets a column and a ratio of its own. `stiff` runs the paper's stiff
# point instead (k_n = 2e7, k_t = 2/7 k_n, dt = 1e-5, the sweep's stiff_kn), from the same
# flowing state after 15 tau at the stiff settings: the soft overlaps throw the pile up when the
# stiffness jumps, and it takes about that long to fall back into a dense flow (phi 0.58; about 5
# minutes on 2 cores). PEER_INIT=FILE.data starts from a state made before instead, which must
# already be at the chosen stiffness (it gets only 0.01 tau more).
# PEER_SET="KEY=VALUE ..." passes more chute settings (e.g. skin=0.05), which the deck follows.
set -euo pipefail
init=${PEER_INIT:+$(realpath "$PEER_INIT")} # before the cd: a path relative to the caller
cd "$(dirname "$0")/.."
IFS=, read -r -a bins <<< "${1:-build/chute}"
for k in "${!bins[@]}"; do bins[$k]=$(realpath "${bins[$k]}"); done
bin=${bins[0]}
steps=${2:-2000}
rounds=${3:-2}
state=${4:-soft}
# The settings of the state, the deck and the runs. Soft, too, gets a short run at them, so that
# the deck chute writes carries PEER_SET.
case $state in
  soft) settings=(--set kn=2e5 --set dt=1e-4) dt=1e-4 settle=0.05 ;;
  stiff) settings=(--set kn=2e7 --set dt=1e-5) dt=1e-5 settle=15 ;;
  *) echo "peer-lammps: the 4th argument is soft or stiff, not '$state'" >&2; exit 2 ;;
esac
read -r -a extra <<< "${PEER_SET:-}"
for kv in ${extra[@]+"${extra[@]}"}; do settings+=(--set "$kv"); done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v lmp > /dev/null || { echo "peer-lammps: lmp not found (Debian package lammps)"; exit 1; }

if [ -n "$init" ]; then
  settle=0.01
  echo "peer-lammps: starting from $init ($state)"
else
  echo "peer-lammps: preparing the flowing state (8 tau at 24 degrees, N = 8000, then $settle tau $state)"
  OMP_NUM_THREADS=2 "$bin" run --quiet --no-plots --set time=8 --set dump_every=0 --out "$work/soft" > /dev/null
  init=$work/soft/final.data
fi
# The state both codes start from, and the deck chute writes for it, at the chosen stiffness.
OMP_NUM_THREADS=2 "$bin" run --quiet --no-plots --set init="$init" "${settings[@]}" \
  --set time="$settle" --set dump_every=0 --out "$work/state" > /dev/null
atoms=$(grep -cE '^[0-9]+ [12] ' "$work/state/final.data")
# The deck chute wrote, with the step count of this benchmark and quiet thermo.
sed -e "s/^run .*/run $steps/" -e "s/^thermo [0-9]*/thermo $steps/" "$work/state/in.lammps" > "$work/state/bench.in"

lammps_rate() { # ranks
  (cd "$work/state" && OMP_NUM_THREADS=1 mpirun --allow-run-as-root --oversubscribe -np "$1" \
    lmp -in bench.in -log "log.$1" -screen none > /dev/null)
  awk -v n="$atoms" '/^Loop time of/ { printf "%.0f", n * $9 / $4 }' "$work/state/log.$1"
}
chute_rate() { # binary index
  rm -rf "$work/c"
  OMP_NUM_THREADS=2 "$1" run --quiet --no-plots --set init="$work/state/final.data" "${settings[@]}" \
    --set time="$(awk -v s="$steps" -v dt="$dt" 'BEGIN { print s * dt }')" --set dump_every=0 \
    --set thermo_every=1 --out "$work/c" > /dev/null
  cp "$work/c/summary.json" "$work/summary.$2.json"
  /usr/bin/python3 -c "import json,sys; print(round(json.load(open(sys.argv[1]))['particle_steps_per_second']))" "$work/c/summary.json"
}

for k in "${!bins[@]}"; do echo "chute $((k + 1)): ${bins[$k]}"; done
header=$(printf "%-6s" round)
for k in "${!bins[@]}"; do header+=$(printf " %14s" "chute $((k + 1))"); done
header+=$(printf " %14s %14s" "lammps 2 rks" "lammps 1 rk")
for k in "${!bins[@]}"; do header+=$(printf " %8s %8s" "$((k + 1)) vs 2" "$((k + 1)) vs 1"); done
echo "$header"
for r in $(seq 1 "$rounds"); do
  rates=()
  for k in "${!bins[@]}"; do rates+=("$(chute_rate "${bins[$k]}" "$k")"); done
  l2=$(lammps_rate 2); l1=$(lammps_rate 1)
  line=$(printf "%-6s" "$r")
  for c in "${rates[@]}"; do line+=$(printf " %14s" "$c"); done
  line+=$(printf " %14s %14s" "$l2" "$l1")
  for c in "${rates[@]}"; do
    line+=$(printf " %8.2f %8.2f" "$(awk -v a="$c" -v b="$l2" 'BEGIN{print a/b}')" \
      "$(awk -v a="$c" -v b="$l1" 'BEGIN{print a/b}')")
  done
  echo "$line"
done
echo "(particle-steps per second, $atoms spheres incl. bed, $steps steps per run, $state, $(nproc) cores)"
# Where each code's time went in the last round: LAMMPS's own timing breakdown on 2 ranks, and the
# list rebuilds and contacts of both, which the stiff point's smaller steps change.
awk '/^(Pair|Neigh|Comm|Modify|Other) +\|/ { s = s sprintf(" %s %s%%", $1, $NF) }
     /^Neighbor list builds/ { b = $NF }
     END { printf "lammps 2 rks, last round:%s; list builds %s\n", s, b }' "$work/state/log.2"
for k in "${!bins[@]}"; do
  /usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"chute {int(sys.argv[2]) + 1}, last round: list builds {j['neighbour_rebuilds']}, contacts {j['contacts']}\")" "$work/summary.$k.json" "$k"
done
