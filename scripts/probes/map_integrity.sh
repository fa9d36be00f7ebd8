#!/usr/bin/env bash
# Map integrity probes (issue 17), measured on the built CLI: a masked drive killed (SIGKILL) at random
# moments, then rerun; the disk filling up during a drive; two writers at once. After each, the map must
# be exactly the previous or the next generation (scripts/probes/map_hash.py). Prints one line per probe.
#   scripts/probes/map_integrity.sh [TRIALS=20] [WORK=/tmp/perennial_probe]
set -euo pipefail
cd "$(dirname "$0")/../.."
P=$PWD/build/release/perennial
HASH="python3 $PWD/scripts/probes/map_hash.py"
trials=${1:-20}
work=${2:-/tmp/perennial_probe}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
$P simulate --out sim --days 2 --route-length 400 > /dev/null
$P build-map --dataset sim/day-01 --out map0 > /dev/null
h0=$($HASH map0)
cp -r map0 ref && $P localize --map ref --dataset sim/day-02 --update masked --out run_ref > /dev/null
h1=$($HASH ref)
echo "previous generation $h0, next generation $h1"
t0=$(date +%s.%N); cp -r map0 timing && $P localize --map timing --dataset sim/day-02 --update masked --out run_t > /dev/null
run_s=$(python3 -c "import time; print(round(time.time() - $t0, 2))")
echo "a drive takes ${run_s} s"

old=0 new=0 bad=0 rerun_bad=0
for k in $(seq 1 "$trials"); do
  rm -rf "m$k" && cp -r map0 "m$k"
  delay=$(python3 -c "import random; print(round(random.uniform(0, $run_s * 1.05), 3))")
  $P localize --map "m$k" --dataset sim/day-02 --update masked --out "r$k" > /dev/null 2>&1 & pid=$!
  sleep "$delay"; kill -9 $pid 2> /dev/null || true; wait $pid 2> /dev/null || true
  h=$($HASH "m$k")
  if [ "$h" = "$h0" ]; then old=$((old + 1)); elif [ "$h" = "$h1" ]; then new=$((new + 1)); else bad=$((bad + 1)); fi
  # A killed drive run again: its update is applied once (or not again if it had committed).
  if [ "$h" = "$h0" ]; then
    $P localize --map "m$k" --dataset sim/day-02 --update masked --out "r$k" > /dev/null 2>&1
    [ "$($HASH "m$k")" = "$h1" ] || rerun_bad=$((rerun_bad + 1))
  fi
  rm -rf "m$k" "r$k"
done
echo "kill -9 at $trials random moments: $old previous generation, $new next generation, $bad other; reruns not equal to the next generation: $rerun_bad"

# Disk full: the map on a tmpfs just large enough for it, then filled.
if mkdir -p full && mount -t tmpfs -o size=$(( $(du -sk map0 | cut -f1) + 2048 ))k tmpfs full 2> /dev/null; then
  cp -r map0 full/map && dd if=/dev/zero of=full/filler bs=64k 2> /dev/null || true
  set +e; $P localize --map full/map --dataset sim/day-02 --update masked --out run_full > full_out.txt 2>&1; code=$?; set -e
  echo "disk full: exit $code, map $([ "$($HASH full/map)" = "$h0" ] && echo 'is the previous generation' || echo CHANGED): $(tail -1 full_out.txt)"
  umount full
else
  echo "disk full: skipped (cannot mount a tmpfs here)"
fi

# Two writers at once: the second fails at once (exit 75) or, with --wait, runs after the first.
cp -r map0 two
set +e
$P localize --map two --dataset sim/day-02 --update masked --out ra > /dev/null 2>&1 & a=$!
sleep 0.3
$P localize --map two --dataset sim/day-01 --update masked --out rb > two_out.txt 2>&1; b=$?
wait $a; a_code=$?
set -e
echo "two writers, no --wait: first exit $a_code, second exit $b ($(tail -1 two_out.txt)); map $([ "$($HASH two)" = "$h1" ] && echo 'is the first drive'"'"'s generation' || echo CHANGED)"
cp -r map0 ab && $P localize --map ab --dataset sim/day-02 --update masked --out s1 > /dev/null && $P localize --map ab --dataset sim/day-01 --update masked --out s2 > /dev/null
cp -r map0 ba && $P localize --map ba --dataset sim/day-01 --update masked --out s3 > /dev/null && $P localize --map ba --dataset sim/day-02 --update masked --out s4 > /dev/null
cp -r map0 both
$P localize --map both --dataset sim/day-02 --update masked --out w1 --wait > /dev/null 2>&1 & a=$!
$P localize --map both --dataset sim/day-01 --update masked --out w2 --wait > /dev/null 2>&1 & b=$!
wait $a; wait $b
hb=$($HASH both)
echo "two writers with --wait: map $([ "$hb" = "$($HASH ab)" ] || [ "$hb" = "$($HASH ba)" ] && echo 'equals a serial order of the two drives' || echo 'LOST AN UPDATE')"
