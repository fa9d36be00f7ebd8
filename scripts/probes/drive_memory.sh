#!/usr/bin/env bash
# Peak RSS of a masked drive against its length (issue 17, docs/map-generations.md "Memory of a drive"):
# day 1 of the built-in lot with the route's block looped N times (its waypoints repeated, 5 m/s),
# localized on the map of day 2 of the plain lot; optionally a baseline binary beside the built one, whose
# outputs and map must then be the same (timing fields and generation dates aside). One line per drive.
#   scripts/probes/drive_memory.sh [LOOPS="1 8 24"] [WORK=/tmp/perennial_memory] [BASELINE_CLI]
set -euo pipefail
cd "$(dirname "$0")/../.."
P=$PWD/build/release/perennial
loops=${1:-"1 8 24"}
work=${2:-/tmp/perennial_memory}
base=${3:-}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
$P simulate --out lot --days 2 > /dev/null
$P build-map --dataset lot/day-02 --out map > /dev/null
$P mask from-geojson map lot/world/fixed_structures.geojson > /dev/null
lap="[147.5, -1.5], [147.5, 19.7], [-7.5, 19.7], [-7.5, -1.5]"
drive() {  # drive BIN TAG DAY -> "rss_kb cpu_s"
  rm -rf "m_$2" "run_$2" && cp -r map "m_$2"
  /usr/bin/time -f "%M %U %S" "$1" localize --map "m_$2" --dataset "$3" --update masked --out "run_$2" \
    > /dev/null 2> "time_$2"
  tail -1 "time_$2" | awk '{printf "%d %.2f", $1, $2 + $3}'
}
same() {  # same TAG_A TAG_B: outputs and committed map equal
  cmp -s "run_$1/trajectory.tum" "run_$2/trajectory.tum" && cmp -s "run_$1/errors.csv" "run_$2/errors.csv" &&
    diff -q -r -x generations "m_$1" "m_$2" > /dev/null && echo same || echo DIFFERENT
}
for n in $loops; do
  route="[[-4.5, -28], [-4.5, -1.5], $(for _ in $(seq "$n"); do printf '%s, ' "$lap"; done)[144.5, -1.5], [144.5, -28]]"
  sed "s|^  waypoints: \[\[-4.5, -28\].*|  waypoints: $route|" lot/world/world.yaml > "world_$n.yaml"
  $P simulate --out "sim_$n" --world "world_$n.yaml" --days 1 --threads 1 > /dev/null
  read -r rss cpu <<< "$(drive "$P" "new_$n" "sim_$n/day-01")"
  seconds=$(awk '/^drive_duration_s:/ {printf "%.0f", $2}' "run_new_$n/summary.yaml")
  line="$n loops: ${seconds} s of drive, peak RSS $((rss / 1024)) MB, CPU ${cpu} s"
  if [ -n "$base" ]; then
    read -r brss bcpu <<< "$(drive "$base" "base_$n" "sim_$n/day-01")"
    line="$line; baseline $((brss / 1024)) MB, CPU ${bcpu} s, outputs and map $(same "new_$n" "base_$n")"
  fi
  echo "$line"
done
