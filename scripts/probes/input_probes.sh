#!/usr/bin/env bash
# Issue 17's input probes on the built CLI (crashes and hangs, small inputs with huge costs, a recorder
# killed mid-write, drives that do not belong to the map): each run with a 120 s timeout, printing its exit
# code, wall time, peak RSS and last output line, and whether the map it was given is unchanged.
#   scripts/probes/input_probes.sh [WORK=/tmp/perennial_inputs]
set -uo pipefail
cd "$(dirname "$0")/../.."
P=$PWD/build/release/perennial
HASH="python3 $PWD/scripts/probes/map_hash.py"
work=${1:-/tmp/perennial_inputs}
rm -rf "$work" && mkdir -p "$work" && cd "$work"
$P simulate --out sim --days 2 --route-length 400 > /dev/null
$P build-map --dataset sim/day-01 --out map > /dev/null
h0=$($HASH map)
run() {  # run NAME CMD...: one line
  local name=$1
  shift
  /usr/bin/time -f "%e %M" -o time.txt timeout 120 "$@" > out.txt 2>&1
  local rc=$?
  read -r wall rss < <(tail -1 time.txt)
  echo "$name: exit $rc, ${wall} s, $((rss / 1024)) MB, map $([ "$($HASH map)" = "$h0" ] && echo unchanged || echo CHANGED): $(grep -v '^\s*$' out.txt | tail -1 | cut -c1-200)"
}
day() {  # day NAME: a copy of sim/day-02 as links, to edit
  rm -rf "$1" && mkdir "$1" && for f in "$PWD"/sim/day-02/*; do ln -s "$f" "$1/"; done
}

# Crashes and hangs.
$P map checkout --map map --out badname 1 > /dev/null 2>&1  # a plain map: its tiles/ is what is read
cp "$(ls badname/tiles/tile_*.png | head -1)" badname/tiles/tile_050_0.png
run "map info, a tile name that does not round-trip" $P map info badname
grep -h warning out.txt | head -1
run "map export, the same" $P map export --map badname --png badname.png
run "map export --region=-1e9,-1e9,1e9,1e9" $P map export map --png huge.png --region=-1e9,-1e9,1e9,1e9
day fifo && rm fifo/wheel_speeds.csv && mkfifo fifo/wheel_speeds.csv
run "a FIFO as wheel_speeds.csv" $P localize --map map --dataset fifo --update none --out r_fifo
day zero && rm zero/imu.csv && ln -s /dev/zero zero/imu.csv
run "/dev/zero as imu.csv" $P localize --map map --dataset zero --update none --out r_zero
printf '{"type":"FeatureCollection","features":[{"type":"Feature","properties":{"radius_m":1e9},"geometry":{"type":"Point","coordinates":[-1.55,47.2488]}}]}' > huge_point.geojson
cp -r map mask_map
run "GeoJSON point of radius 1e9 m" $P mask from-geojson --map mask_map huge_point.geojson
run "GeoJSON grow 1e9 m" $P mask from-geojson --map mask_map --grow 1e9 sim/world/fixed_structures.geojson

# Small inputs, huge costs.
cp -r map bigpng && t=$(find bigpng -name 'tile_*.png' | head -1) &&
  python3 -c "
import struct, sys, zlib
raw = b'\x89PNG\r\n\x1a\n'
ihdr = struct.pack('>IIBBBBB', 65535, 65535, 8, 0, 0, 0, 0)
chunk = lambda k, d: struct.pack('>I', len(d)) + k + d + struct.pack('>I', zlib.crc32(k + d) & 0xffffffff)
open(sys.argv[1], 'wb').write(raw + chunk(b'IHDR', ihdr) + chunk(b'IDAT', zlib.compress(b'\0' * 1000)) + chunk(b'IEND', b''))
" "$t"
run "a 1 KB tile PNG claiming 65535x65535" $P map export bigpng --png big.png
head -c 1000000000 /dev/zero | bzip2 -9 > bomb.clf.bz2
run "a $(stat -c %s bomb.clf.bz2)-byte .clf.bz2 of 1 GB" $P build-map --dataset bomb.clf.bz2 --out bomb_map
run "localize --poses 100000000" $P localize --map map --dataset sim/day-02 --update none --out r_poses --poses 100000000

# A recorder killed mid-write, a corrupt record stamp.
day cut && rm cut/lidar.pcap && head -c $(( $(stat -c %s sim/day-02/lidar.pcap) - 700 )) sim/day-02/lidar.pcap > cut/lidar.pcap
run "pcap cut inside its last record" $P localize --map map --dataset cut --update none --out r_cut
grep -h 'warn' out.txt | head -1
day stamp && rm stamp/lidar.pcap && cp sim/day-02/lidar.pcap stamp/lidar.pcap &&
  python3 -c "
import sys
import struct
f = open(sys.argv[1], 'r+b'); off = 24
for _ in range(1000):
    f.seek(off + 8); off += 16 + struct.unpack('<I', f.read(4))[0]
f.seek(off); f.write(struct.pack('<I', 0x7fffffff))
" stamp/lidar.pcap
run "pcap with one corrupt record stamp (record 1000)" $P localize --map map --dataset stamp --update none --out r_stamp
grep -h 'warn' out.txt | head -2

# Drives that do not belong to the map.
day geo && rm geo/dataset.yaml && sed 's/^  latitude_deg: \(.*\)$/  latitude_deg: 47.2489/' sim/day-02/dataset.yaml > geo/dataset.yaml
cp -r map geo_map && h_geo=$($HASH geo_map)
run "dataset georeference 11 m from the map's origin" $P localize --map geo_map --dataset geo --update masked --out r_geo
[ "$($HASH geo_map)" = "$h_geo" ] && echo "  (its map unchanged)" || echo "  (ITS MAP CHANGED)"
day lon && rm lon/dataset.yaml && sed 's/^  longitude_deg: .*/  longitude_deg: 100/' sim/day-02/dataset.yaml > lon/dataset.yaml
run "dataset longitude 100" $P localize --map map --dataset lon --update masked --out r_lon
mkdir empty_map && cp map/map.yaml empty_map/
run "a map with no tiles" $P localize --map empty_map --dataset sim/day-02 --update masked --out r_empty
day fast && rm fast/wheel_speeds.csv && awk -F, 'BEGIN {OFS = ","} NR == 500 {$2 = $3 = $4 = $5 = 1e6} {print}' sim/day-02/wheel_speeds.csv > fast/wheel_speeds.csv
cp -r map fast_map
run "one wheel reading of 1e6 m/s" $P localize --map fast_map --dataset fast --update masked --out r_fast
day gyro && rm gyro/imu.csv && awk -F, 'BEGIN {OFS = ","} NR == 2000 {$4 = 50} {print}' sim/day-02/imu.csv > gyro/imu.csv
cp -r map gyro_map
run "one gyro reading of 50 rad/s" $P localize --map gyro_map --dataset gyro --update masked --out r_gyro
