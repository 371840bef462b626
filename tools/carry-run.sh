#!/usr/bin/env bash
# Carries a chute run or sweep folder to another machine or session: its exact checkpoints and
# thermo tables (gzipped), settings and results, without the particle and contact dumps.
#
#   tools/carry-run.sh save [--stop] RUN_DIR CARRY_DIR   copy RUN_DIR's resumable state to CARRY_DIR
#   tools/carry-run.sh restore CARRY_DIR RUN_DIR         make RUN_DIR from it; then chute resume RUN_DIR
#
# With --stop, a chute still running in RUN_DIR (or in its subfolders: stiff point, branches) is
# waited for until it writes its next checkpoint and is then stopped, so that little of what it
# has done is thrown away. `chute resume` of the restored folder continues bit for bit: its
# thermo.csv carries on and a sweep's averages live in its checkpoints; its dumps hold only the
# frames written after the restore. A plain `chute run` whose in-run analysis reads its samples
# back from the dumps (it has dump.contacts) keeps both dumps, so its analysis stays whole.
# A file still larger than CARRY_PART_BYTES (default 1000000) once gzipped is carried in parts
# (NAME.part-000, ...) with its checksum in CARRIED, so that no tracked file grows past what a
# repository takes well; restore joins and checks them.
set -euo pipefail

die() { echo "carry-run: $*" >&2; exit 1; }
usage() { die "usage: tools/carry-run.sh save [--stop] RUN_DIR CARRY_DIR | restore CARRY_DIR RUN_DIR"; }
readonly marker=CARRIED
readonly partBytes=${CARRY_PART_BYTES:-1000000}
[[ "$partBytes" =~ ^[1-9][0-9]*$ ]] || die "CARRY_PART_BYTES=$partBytes: expected a whole number of bytes"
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
  local excludes=(--exclude=.chute.lock --exclude='*.tmp')
  if [[ ! -f "$dir/dump.contacts" ]]; then
    excludes+=(--exclude=dump.lammpstrj --exclude=dump.contacts)
  fi
  local tmp="$carry.tmp.$$"
  trap 'rm -rf "$tmp"' EXIT
  rm -rf "$tmp"
  mkdir -p "$tmp"
  tar -C "$dir" "${excludes[@]}" -cf - . | tar -C "$tmp" -xf -
  # Checkpoints and thermo tables are stored gzipped (2.5 MB -> 1.3 MB and 1.9 MB -> 0.7 MB at
  # N = 8000), so a carried run stays small; without name or time stamp (-n), so that a file
  # that did not change carries to the same bytes and git stores nothing new for it.
  find "$tmp" \( -name '*.chk' -o -name 'thermo.csv' \) -exec gzip -9 -n {} +
  local big splits=()
  while IFS= read -r -d '' big; do
    # Three-digit suffixes: up to 1000 parts, 1 GB at the default part size.
    split -b "$partBytes" -d -a 3 -- "$big" "$big.part-"
    local bytes
    bytes=$(stat -c %s "$big")
    splits+=("split: $(sha256sum < "$big" | cut -d' ' -f1) $bytes \
$(((bytes + partBytes - 1) / partBytes)) ${big#"$tmp"/}")
    rm -- "$big"
  done < <(find "$tmp" -type f -size +"$partBytes"c -print0)
  local newest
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
    ((${#splits[@]} == 0)) || printf '%s\n' "${splits[@]}"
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
  # Unpacked beside the destination and moved into place only when whole, so a damaged archive
  # leaves no half-restored run behind.
  local tmp
  tmp=$(mktemp -d "$(dirname "$dir")/.carry-restore.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  cp -a "$carry/." "$tmp"
  rm -f "$tmp/$marker"
  local sum bytes parts name rest
  while read -r sum bytes parts name; do
    [[ "$parts" =~ ^[0-9]+$ && -n "$name" ]] || die "$carry/$marker: damaged split line"
    local i part
    : > "$tmp/$name"
    for ((i = 0; i < parts; ++i)); do
      part=$(printf '%s.part-%03d' "$tmp/$name" "$i")
      [[ -f "$part" ]] || die "$carry/${part#"$tmp"/}: missing (one of $parts parts of $name)"
      cat -- "$part" >> "$tmp/$name"
      rm -- "$part"
    done
    [[ "$(stat -c %s "$tmp/$name")" == "$bytes" &&
      "$(sha256sum < "$tmp/$name" | cut -d' ' -f1)" == "$sum" ]] ||
      die "$carry/$name.part-*: damaged (joined, they do not give the file that was saved)"
  done < <(sed -n 's/^split: //p' "$carry/$marker")
  rest=$(find "$tmp" -name '*.part-[0-9][0-9][0-9]' -print -quit)
  [[ -z "$rest" ]] || die "$carry/${rest#"$tmp"/}: a part that $marker does not list"
  local gz
  while IFS= read -r -d '' gz; do
    gunzip -q "$gz" 2> /dev/null || die "$carry/${gz#"$tmp"/}: damaged (not a whole gzip file)"
  done < <(find "$tmp" \( -name '*.chk.gz' -o -name 'thermo.csv.gz' \) -print0)
  mv "$tmp" "$dir"
  trap - EXIT
  echo "carry-run: restored $dir; continue it with: chute resume $dir"
}

case "${1:-}" in
  save) shift; save "$@" ;;
  restore) shift; restore "$@" ;;
  *) usage ;;
esac
