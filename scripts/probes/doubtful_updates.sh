#!/usr/bin/env bash
# Doubtful-update probes (issue 17), on the built CLI: day 2 of a simulated campaign localized on the
# day-1 map (masked update) with 14 s of wheel speeds cut at several moments, and with one GPS fix moved
# 0.05 deg of latitude (5.6 km). Prints, per probe, the map updates written, the worst position error at
# an update and the worst of the drive, and the exit code.
#   scripts/probes/doubtful_updates.sh [WORK=/tmp/perennial_doubtful] [PERENNIAL=build/release/perennial]
set -euo pipefail
cd "$(dirname "$0")/../.."
P=$(realpath "${2:-build/release/perennial}")
work=${1:-/tmp/perennial_doubtful}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
$P simulate --out sim --days 2 > /dev/null
$P build-map --dataset sim/day-01 --out map1 > /dev/null
t0=$(sed -n 2p sim/day-02/wheel_speeds.csv | cut -d, -f1)

# A copy of day 2 whose CSV $2 is filtered by the awk program $3.
edited_day() {
  rm -rf "$1" && mkdir "$1"
  for f in "$PWD"/sim/day-02/*; do ln -s "$f" "$1/"; done
  rm "$1/$2"
  awk -F, -v t0="$t0" 'BEGIN { OFS = "," } '"$3" "sim/day-02/$2" > "$1/$2"
}

score() {  # run folder -> "updates, worst error at an update, worst error"
  python3 - "$1/errors.csv" << 'EOF'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
err = lambda r: math.hypot(float(r['lateral_m']), float(r['longitudinal_m']))
up = [err(r) for r in rows if r['map_updated'] == '1']
print(f"{len(up)} updates, worst at an update {max(up, default=0):.3f} m, worst {max(map(err, rows)):.2f} m")
EOF
}

probe() {  # name, day folder
  rm -rf "map_$1" && cp -r map1 "map_$1"
  set +e
  $P localize --map "map_$1" --dataset "$2" --update masked --out "run_$1" > "log_$1" 2>&1
  rc=$?
  set -e
  echo "$1: exit $rc, $(score "run_$1")"
}

probe clean sim/day-02
for a in 10 25 40 80 100 115; do
  edited_day "gap$a" wheel_speeds.csv 'NR == 1 || $1 < t0 + '"$a"' || $1 > t0 + '"$a"' + 14'
  probe "gap_at_${a}s" "gap$a"
done
edited_day gps gps.csv 'NR == 60 { $2 = sprintf("%.10f", $2 + 0.05) } { print }'
probe gps_fix_5.6km_off gps
grep -h "outlier" log_gps_fix_5.6km_off || echo "(no outlier warning)"
