#!/usr/bin/env bash
# Peak RSS and CPU of `perennial build-map` on day folders of different lengths (issue 17, docs/
# map-generations.md "Memory of a drive"), beside a baseline binary whose map, trajectory and printed frame
# errors must be the same (generation records compared but their `date:` lines). One line per day folder.
#   scripts/probes/build_map_memory.sh BASELINE_CLI WORK DAY...
# (the day folders: scripts/probes/drive_memory.sh makes looped drives in WORK/sim_N/day-01). With
# REUSE_BASE=1 a baseline run already in WORK is kept (ONLY_BASE=1 makes it: BASELINE_CLI alone).
set -euo pipefail
P=$(cd "$(dirname "$0")/../.." && pwd)/build/release/perennial
base=$1 work=$2
shift 2
mkdir -p "$work"
build() {  # build BIN TAG DAY -> "rss_kb cpu_s"
  rm -rf "$work/map_$2" "$work/traj_$2.tum"
  /usr/bin/time -f "%M %U %S" "$1" build-map --dataset "$3" --out "$work/map_$2" \
    --trajectory-out "$work/traj_$2.tum" > "$work/out_$2.txt" 2> "$work/time_$2"
  tail -1 "$work/time_$2" | awk '{printf "%d %.2f", $1, $2 + $3}'
}
same() {  # same TAG_A TAG_B: tiles, generation records (but dates), trajectory and frame errors equal
  local a=$work/map_$1 b=$work/map_$2
  diff -q -r -x generations "$a" "$b" > /dev/null || { echo DIFFERENT-tiles; return; }
  diff -q <(cd "$a/generations" && find . -type f | sort) <(cd "$b/generations" && find . -type f | sort) \
    > /dev/null || { echo DIFFERENT-generations; return; }
  for f in $(cd "$a/generations" && find . -type f); do
    cmp -s <(grep -v '^ *date:' "$a/generations/$f") <(grep -v '^ *date:' "$b/generations/$f") ||
      { echo "DIFFERENT-$f"; return; }
  done
  cmp -s "$work/traj_$1.tum" "$work/traj_$2.tum" || { echo DIFFERENT-trajectory; return; }
  cmp -s <(grep '^frame pose error' "$work/out_$1.txt") <(grep '^frame pose error' "$work/out_$2.txt") ||
    { echo DIFFERENT-errors; return; }
  echo same
}
only_base=${ONLY_BASE:-0}
for day in "$@"; do
  tag=$(echo "$day" | tr '/' '_')
  if [ "$only_base" = 1 ]; then build "$base" "base$tag" "$day" && echo " $day (baseline)"; continue; fi
  read -r rss cpu <<< "$(build "$P" "new$tag" "$day")"
  if [ "${REUSE_BASE:-0}" = 1 ] && [ -s "$work/time_base$tag" ]; then
    read -r brss bcpu <<< "$(tail -1 "$work/time_base$tag" | awk '{printf "%d %.2f", $1, $2 + $3}')"
  else
    read -r brss bcpu <<< "$(build "$base" "base$tag" "$day")"
  fi
  seconds=$(awk -F, 'NR == 2 {t0 = $1} NR > 1 {t = $1} END {printf "%.0f", t - t0}' "$day/wheel_speeds.csv")
  echo "$day: ${seconds} s of drive, peak RSS $((rss / 1024)) MB (baseline $((brss / 1024)) MB), CPU ${cpu} s" \
    "(baseline ${bcpu} s), map, trajectory and errors $(same "new$tag" "base$tag")"
done
