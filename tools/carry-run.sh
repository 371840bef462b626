#!/usr/bin/env bash
# Carries a chute run or sweep folder to another machine or session as one compact folder: its
# exact checkpoint (whole, as chute wrote it), settings and finished results, without the
# particle and contact dumps and without the thermo tables, so that it can be committed once at
# a meaningful stage and removed when the run is done.
#
#   tools/carry-run.sh save [--stop] RUN_DIR CARRY_DIR   copy RUN_DIR's resumable state to CARRY_DIR
#   tools/carry-run.sh restore CARRY_DIR RUN_DIR         make RUN_DIR from it; then chute resume RUN_DIR
#
# With --stop, a chute still running in RUN_DIR (or in its subfolders: stiff point, branches) is
# waited for until it writes its next checkpoint and is then stopped, so that little of what it
# has done is thrown away. `chute resume` of the restored folder continues bit for bit: a sweep's
# averages live in its checkpoints, and its thermo.csv and dumps start afresh (with their header)
# from the checkpoint on. Nothing is compressed or split: CARRIED lists each file's SHA-256, and
# restore refuses a folder whose files differ from it. So that the stepping time of the tables
# left behind is not lost, save appends it to STAGES (kept in the folder across restores; each
# thermo row's steps since the one before over its rate: chute-tools stepping-time). It
# includes the rows after the checkpoint that the resumed run steps again: a few tau for a run
# stopped with --stop, up to one checkpoint interval for each other branch of a branch sweep or
# for a run that had died.
set -euo pipefail

die() { echo "carry-run: $*" >&2; exit 1; }
usage() { die "usage: tools/carry-run.sh save [--stop] RUN_DIR CARRY_DIR | restore CARRY_DIR RUN_DIR"; }
readonly marker=CARRIED
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
readonly here
command -v flock > /dev/null || die "flock not found (Debian package util-linux)"

locks() { find "$1" -name .chute.lock -ignore_readdir_race 2> /dev/null || true; }

# Whether any chute holds a lock in the folder (chute holds its folder's for its whole run).
locked() {
  local lock
  while IFS= read -r lock; do
    flock -n "$lock" true 2> /dev/null || return 0
  done < <(locks "$1")
  return 1
}

# Process ids holding any of the folder's lock files open.
holders() {
  local lock fd pid
  while IFS= read -r lock; do
    for fd in /proc/[0-9]*/fd/*; do
      if [[ "$fd" -ef "$lock" ]]; then
        pid=${fd#/proc/}
        echo "${pid%%/*}"
      fi
    done
  done < <(locks "$1") | sort -u
}

# Some checkpoint in the folder written after the reference file (a removed one does not count).
checkpointAfter() {
  [[ -n "$(find "$1" -name checkpoint.chk -newer "$2" -ignore_readdir_race -print -quit \
    2> /dev/null || true)" ]]
}

stopAtCheckpoint() {
  local dir=$1 ref waited=0 limit=${CARRY_WAIT_SECONDS:-1800}
  [[ "$limit" =~ ^[0-9]+$ ]] || die "CARRY_WAIT_SECONDS=$limit: expected a whole number of seconds"
  ref=$(mktemp)
  echo "carry-run: waiting for the next checkpoint in $dir (at most $limit s)" >&2
  until checkpointAfter "$dir" "$ref"; do
    if ! locked "$dir"; then
      rm -f "$ref"
      echo "carry-run: $dir: the run ended by itself while waiting" >&2
      return 0
    fi
    ((waited++ < limit * 5)) || { rm -f "$ref"; die "$dir: no new checkpoint within $limit s; nothing stopped"; }
    sleep 0.2
  done
  rm -f "$ref"
  local pids
  pids=$(holders "$dir" | tr '\n' ' ')
  [[ -n "${pids// /}" ]] && kill -KILL $pids 2> /dev/null || true
  for _ in $(seq 100); do
    locked "$dir" || return 0
    sleep 0.1
  done
  die "$dir: still locked after stopping its chute (pids: $pids)"
}

# Seconds of stepping in the thermo tables under $1 (chute-tools stepping-time, the count that
# compare-paper adds to STAGES); a table that cannot be read stops the save.
steppingSeconds() {
  local seconds
  seconds=$("$here/chute-tools" stepping-time "$1") || die "$1: a thermo table could not be read"
  [[ "$seconds" =~ ^[0-9]+\.[0-9]$ ]] || die "$1: stepping time '$seconds' is not a number"
  echo "$seconds"
}

save() {
  local stop=0
  if [[ "${1:-}" == "--stop" ]]; then stop=1; shift; fi
  [[ $# -eq 2 ]] || usage
  local dir carry
  dir=$(realpath -m -- "$1")
  carry=$(realpath -m -- "$2")
  [[ -d "$dir" ]] || die "$1: not a folder"
  [[ -f "$dir/config.toml" ]] || die "$1: not a chute run folder (no config.toml)"
  [[ "$carry" != "$dir" && "$carry/" != "$dir/"* && "$dir/" != "$carry/"* ]] ||
    die "$2: must lie outside $1 (and not contain it)"
  if [[ -e "$carry" && ! -f "$carry/$marker" && -n "$(ls -A "$carry" 2> /dev/null)" ]]; then
    die "$2: exists and was not made by carry-run.sh; not overwritten"
  fi
  if locked "$dir"; then
    ((stop)) || die "$1: a chute is running in it; pass --stop to stop it at its next checkpoint"
    stopAtCheckpoint "$dir"
  fi
  local excludes=(--exclude=.chute.lock --exclude='*.tmp' --exclude=thermo.csv
    --exclude="./$marker")
  if [[ ! -f "$dir/dump.contacts" ]]; then
    excludes+=(--exclude=dump.lammpstrj --exclude=dump.contacts)
  fi
  local tmp="$carry.tmp.$$"
  trap 'rm -rf "$tmp"' EXIT
  rm -rf "$tmp"
  mkdir -p "$tmp"
  tar -C "$dir" "${excludes[@]}" -cf - . | tar -C "$tmp" -xf -
  local seconds
  seconds=$(steppingSeconds "$dir")
  echo "stepping_seconds: $seconds until $(date -u '+%Y-%m-%d %H:%M UTC')" >> "$tmp/STAGES"
  local newest sums="" f sum
  while IFS= read -r -d '' f; do
    sum=$(sha256sum < "$tmp/$f" | cut -d' ' -f1)
    [[ "$sum" =~ ^[0-9a-f]{64}$ ]] || die "$1/$f: could not be read for its SHA-256"
    sums+="sha256: $sum $f"$'\n'
  done < <(cd "$tmp" && find . -type f -printf '%P\0' | LC_ALL=C sort -z)
  newest=$(find "$dir" -name checkpoint.chk -printf '%T@ %P\n' 2> /dev/null | sort -n | tail -1 |
    cut -d' ' -f2-)
  {
    echo "carried from $dir on $(date -u '+%Y-%m-%d %H:%M UTC')"
    if [[ -n "$newest" ]]; then
      echo "newest checkpoint: $newest"
      echo "restore: tools/carry-run.sh restore CARRY_DIR RUN_DIR && chute resume RUN_DIR"
    else
      echo "no checkpoint: the run had finished; nothing to resume"
    fi
    printf '%s' "$sums"
  } > "$tmp/$marker"
  rm -rf "$carry"
  mv "$tmp" "$carry"
  trap - EXIT
  echo "carry-run: $1 saved to $2 ($(du -sh "$carry" | cut -f1))"
}

restore() {
  [[ $# -eq 2 ]] || usage
  local carry=$1 dir=$2
  [[ -f "$carry/$marker" ]] || die "$carry: not a folder made by carry-run.sh save (no $marker)"
  [[ ! -e "$dir" ]] || die "$dir: exists; not overwritten (restore into a new folder)"
  mkdir -p "$(dirname "$dir")"
  # Copied beside the destination, checked, and moved into place only when whole, so a damaged
  # carry leaves no half-restored run behind.
  local tmp
  tmp=$(mktemp -d "$(dirname "$dir")/.carry-restore.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  cp -a "$carry/." "$tmp"
  rm -f "$tmp/$marker"
  local line sum name listed=() present=()
  while IFS= read -r line; do
    sum=${line%% *}
    name=${line#* }
    [[ "$sum" =~ ^[0-9a-f]{64}$ && "$name" != "$line" && -n "$name" ]] ||
      die "$carry/$marker: damaged sha256 line"
    [[ -f "$tmp/$name" ]] || die "$carry/$name: missing (listed in $marker)"
    [[ "$(sha256sum < "$tmp/$name" | cut -d' ' -f1)" == "$sum" ]] ||
      die "$carry/$name: damaged (its SHA-256 is not the one in $marker)"
    listed+=("$name")
  done < <(sed -n 's/^sha256: //p' "$carry/$marker")
  while IFS= read -r -d '' name; do present+=("$name"); done \
    < <(cd "$tmp" && find . -type f -printf '%P\0' | LC_ALL=C sort -z)
  [[ "$(printf '%s\n' "${listed[@]}" | LC_ALL=C sort)" == "$(printf '%s\n' "${present[@]}")" ]] ||
    die "$carry: its files are not the ones $marker lists"
  mv "$tmp" "$dir"
  trap - EXIT
  echo "carry-run: restored $dir; continue it with: chute resume $dir"
}

case "${1:-}" in
  save) shift; save "$@" ;;
  restore) shift; restore "$@" ;;
  *) usage ;;
esac
