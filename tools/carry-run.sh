#!/usr/bin/env bash
# Carries a chute run or sweep folder to another machine or session: its exact checkpoints,
# settings, time series and results, without the particle and contact dumps (which can be GBs).
#
#   tools/carry-run.sh save [--stop] RUN_DIR CARRY_DIR   copy RUN_DIR's resumable state to CARRY_DIR
#   tools/carry-run.sh restore CARRY_DIR RUN_DIR         make RUN_DIR from it; then chute resume RUN_DIR
#
# With --stop, a chute still running in RUN_DIR is waited for until it writes its next checkpoint
# and is then stopped, so that nothing it has done since is thrown away. `chute resume` of the
# restored folder continues bit for bit (its thermo.csv carries on; its dumps hold only the frames
# written after the restore; a sweep's averages live in its checkpoints and are not lost).
set -euo pipefail

die() { echo "carry-run: $*" >&2; exit 1; }
usage() { die "usage: tools/carry-run.sh save [--stop] RUN_DIR CARRY_DIR | restore CARRY_DIR RUN_DIR"; }
readonly marker=CARRIED

# Process ids holding the folder's lock file open (chute holds it for its whole run).
holders() {
  local lock=$1/.chute.lock fd pid
  for fd in /proc/[0-9]*/fd/*; do
    if [[ "$fd" -ef "$lock" ]]; then
      pid=${fd#/proc/}
      echo "${pid%%/*}"
    fi
  done | sort -u
}

locked() { [[ -e "$1/.chute.lock" ]] && ! flock -n "$1/.chute.lock" true; }

# The modification time of the newest checkpoint anywhere in the folder (a sweep's stiff point
# or branches keep theirs in subfolders).
newestCheckpoint() {
  find "$1" -name checkpoint.chk -printf '%T@ %p\n' 2>/dev/null | sort -n | tail -1
}

stopAtCheckpoint() {
  local dir=$1 before now waited=0 limit=${CARRY_WAIT_SECONDS:-1800}
  before=$(newestCheckpoint "$dir")
  echo "carry-run: waiting for the next checkpoint in $dir (at most $limit s)" >&2
  while now=$(newestCheckpoint "$dir") && [[ "$now" == "$before" ]]; do
    locked "$dir" || break # the run ended by itself
    ((waited++ < limit * 5)) || die "$dir: no new checkpoint within $limit s; nothing stopped"
    sleep 0.2
  done
  local pids
  pids=$(holders "$dir")
  [[ -n "$pids" ]] && kill -KILL $pids 2>/dev/null || true
  for _ in $(seq 100); do
    locked "$dir" || return 0
    sleep 0.1
  done
  die "$dir: still locked after stopping its chute (pids: $pids)"
}

save() {
  local stop=0
  if [[ "${1:-}" == "--stop" ]]; then stop=1; shift; fi
  [[ $# -eq 2 ]] || usage
  local dir=$1 carry=$2
  [[ -d "$dir" ]] || die "$dir: not a folder"
  [[ -f "$dir/config.toml" ]] || die "$dir: not a chute run folder (no config.toml)"
  if locked "$dir"; then
    ((stop)) || die "$dir: a chute is running in it; pass --stop to stop it at its next checkpoint"
    stopAtCheckpoint "$dir"
  fi
  if [[ -e "$carry" && ! -f "$carry/$marker" ]] && [[ -n "$(ls -A "$carry" 2>/dev/null)" ]]; then
    die "$carry: exists and was not made by carry-run.sh; not overwritten"
  fi
  local tmp="$carry.tmp.$$"
  rm -rf "$tmp"
  mkdir -p "$tmp"
  tar -C "$dir" --exclude=dump.lammpstrj --exclude=dump.contacts --exclude=.chute.lock \
    --exclude='*.tmp' -cf - . | tar -C "$tmp" -xf -
  {
    echo "carried from $(readlink -f "$dir") on $(date -u '+%Y-%m-%d %H:%M UTC')"
    echo "newest checkpoint: $(newestCheckpoint "$dir" | cut -d' ' -f2- | sed "s|^$dir/||")"
    echo "restore: tools/carry-run.sh restore $carry RUN_DIR && chute resume RUN_DIR"
  } > "$tmp/$marker"
  rm -rf "$carry"
  mv "$tmp" "$carry"
  echo "carry-run: $dir saved to $carry ($(du -sh "$carry" | cut -f1))"
}

restore() {
  [[ $# -eq 2 ]] || usage
  local carry=$1 dir=$2
  [[ -f "$carry/$marker" ]] || die "$carry: not a folder made by carry-run.sh save (no $marker)"
  [[ ! -e "$dir" ]] || die "$dir: exists; not overwritten (restore into a new folder)"
  mkdir -p "$(dirname "$dir")"
  cp -a "$carry" "$dir"
  rm -f "$dir/$marker"
  echo "carry-run: restored $dir; continue it with: chute resume $dir"
}

case "${1:-}" in
  save) shift; save "$@" ;;
  restore) shift; restore "$@" ;;
  *) usage ;;
esac
