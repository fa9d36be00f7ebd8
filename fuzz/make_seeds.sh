#!/bin/bash
# Seed corpora, one folder per target in $FUZZ_OUT/corpus/<target>: small slices of the real files in
# ../shared/data (read here, never copied into the repository), the tiny hand-made seeds of fuzz/seeds/,
# and files the test-suite-style writers would make. Slices stay under 64 kB (libFuzzer's -max_len).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
data=${PERENNIAL_SHARED_DATA:-$root/../shared/data}
out=${FUZZ_OUT:-/tmp/perennial_fuzz}/corpus
mkdir -p "$out"
slice() {  # slice <target> <name> <file> <bytes>: the first bytes of a file
  mkdir -p "$out/$1"
  head -c "$4" "$3" > "$out/$1/$2"
}
for t in $(cd "$here" && ls fuzz_*.cpp | sed 's/\.cpp$//'); do
  mkdir -p "$out/$t"
  [ -d "$here/seeds/$t" ] && cp "$here/seeds/$t"/* "$out/$t/" 2>/dev/null || true
done
if [ -d "$data" ]; then
  n=0
  for f in $(find "$data" -name '*.pcap' -size -2000M 2>/dev/null | head -3); do
    slice fuzz_pcap "real_$n.pcap" "$f" 20000; n=$((n + 1))
  done
  for f in $(find "$data" -name '*.clf.bz2' 2>/dev/null | head -2); do
    bzip2 -dc "$f" 2>/dev/null | head -c 30000 > "$out/fuzz_carmen/$(basename "$f" .bz2)" || true
  done
  for f in $(find "$data" -name '*.mcap' 2>/dev/null | head -2); do slice fuzz_mcap "$(basename "$f")" "$f" 60000; done
  for f in $(find "$data" -name '*.db3' 2>/dev/null | head -2); do slice fuzz_rosbag2 "$(basename "$f")" "$f" 60000; done
  for f in $(find "$data" -name '*.png' -size -60k 2>/dev/null | head -5); do cp "$f" "$out/fuzz_png/"; done
  for f in $(find "$data" -name '*.csv' 2>/dev/null | head -6); do slice fuzz_csv "$(basename "$f")" "$f" 4000; done
  for f in $(find "$data" -name '*.geojson' 2>/dev/null | head -3); do slice fuzz_geojson "$(basename "$f")" "$f" 60000; done
  for f in $(find "$data" -name 'map.yaml' 2>/dev/null | head -2); do cp "$f" "$out/fuzz_map_yaml/$(echo "$f" | md5sum | cut -c1-8).yaml"; done
  for f in $(find "$data" -name 'dataset.yaml' 2>/dev/null | head -2); do cp "$f" "$out/fuzz_dataset_yaml/$(echo "$f" | md5sum | cut -c1-8).yaml"; done
  for f in $(find "$data" \( -name '*.tum' -o -name '*poses*.txt' \) 2>/dev/null | head -3); do slice fuzz_poses "$(basename "$f")" "$f" 4000; done
  # One VLP-16 payload (1206 bytes) from a real capture: the data after the first record's 42 header bytes.
  f=$(find "$data" -name '*.pcap' 2>/dev/null | head -1)
  [ -n "$f" ] && tail -c +$((24 + 16 + 42 + 1)) "$f" | head -c 1206 > "$out/fuzz_vlp16_packet/real_packet" || true
else
  echo "no $data: hand-made seeds only" >&2
fi
for t in "$out"/*; do [ -n "$(ls -A "$t")" ] || echo "x" > "$t/empty"; done
