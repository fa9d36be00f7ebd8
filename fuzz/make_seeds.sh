#!/bin/bash
# Seed corpora, one folder per target in $FUZZ_OUT/corpus/<target>:
#  - the small hand-made and simulated seeds committed in fuzz/seeds/<target>/ (crash reproducers too);
#  - slices of the real files of ../shared/data (read here, never copied into the repository);
#  - simulated files made with the CLI ($PERENNIAL_CLI, default build/release/perennial): a 40 m day cut to
#    10 LiDAR packets and 0.1 s of the other streams, exported as .bag and .mcap, and a map built from the
#    whole 40 m day (map.yaml, PNG tiles). Made once in $FUZZ_OUT/sim (delete it to remake).
# Seeds stay under about 64 kB (libFuzzer takes -max_len from the largest).
# Needs $FUZZ_OUT/extract_messages (build.sh makes it).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
data=${PERENNIAL_SHARED_DATA:-$root/../shared/data}
fuzz_out=${FUZZ_OUT:-/tmp/perennial_fuzz}
cli=${PERENNIAL_CLI:-$root/build/release/perennial}
out=$fuzz_out/corpus
sim=$fuzz_out/sim
mkdir -p "$out"
slice() {  # slice <target> <name> <file> <bytes>: the first bytes of a file
  mkdir -p "$out/$1"
  head -c "$4" "$3" >"$out/$1/$2"
}
for t in $(cd "$here" && ls fuzz_*.cpp | sed 's/\.cpp$//'); do
  mkdir -p "$out/$t"
  if [ -d "$here/seeds/$t" ]; then cp "$here/seeds/$t"/* "$out/$t/" 2>/dev/null || true; fi
done
messages() {  # messages <recording>: message bodies for fuzz_ros_messages
  if [ -x "$fuzz_out/extract_messages" ]; then
    "$fuzz_out/extract_messages" "$1" "$out/fuzz_ros_messages" 60000 2>/dev/null || true
  fi
}

if [ -d "$data" ]; then
  # pcap: the first records of both real captures (the MRPT one interleaves position packets, port 8308).
  slice fuzz_pcap nebula.pcap "$data/velodyne/vlp16_nebula_4scans.pcap" 20000
  slice fuzz_pcap mrpt_gps.pcap "$data/velodyne/mrpt_vlp16_gps.pcap" 60000
  # One data payload (1206 bytes after the first record's 16 + 42 header bytes) and one position packet.
  head -c $((24 + 16 + 42 + 1206)) "$data/velodyne/vlp16_nebula_4scans.pcap" | tail -c 1206 \
    >"$out/fuzz_vlp16_packet/real_data_packet"
  python3 - "$data/velodyne/mrpt_vlp16_gps.pcap" "$out/fuzz_vlp16_packet/real_position_packet" <<'EOF'
import struct, sys
d = open(sys.argv[1], 'rb').read()
o = 24
while o + 16 <= len(d):
    n = struct.unpack_from('<I', d, o + 8)[0]
    rec = d[o + 16:o + 16 + n]
    if len(rec) > 42 and struct.unpack_from('>H', rec, 36)[0] == 8308:
        open(sys.argv[2], 'wb').write(rec[42:])
        break
    o += 16 + n
EOF
  # CARMEN: 30 kB of each decompressed log, one also gzip- and bzip2-compressed (the file readers).
  for log in intel aces fr079; do
    bzip2 -dc "$data/carmen/$log.clf.bz2" 2>/dev/null | head -c 30000 >"$out/fuzz_carmen/$log.clf" || true
  done
  gzip -c "$out/fuzz_carmen/aces.clf" >"$out/fuzz_carmen/aces.clf.gz"
  bzip2 -c "$out/fuzz_carmen/fr079.clf" >"$out/fuzz_carmen/fr079.clf.bz2"
  # Poses and relations.
  for f in "$data"/carmen/*.gmapping_poses_rawts.txt "$data"/carmen/*.relations; do
    slice fuzz_poses "$(basename "$f")" "$f" 4000
  done
  # Recordings: the small rosbag2 test files whole, the start of the real ROS 1 bag (its header and first
  # bz2 chunk; the index at the end is cut off) and a one-message copy of the nebula sqlite3 bag with its
  # VelodyneScan cut to 20 packets.
  cp "$data"/rosbag2/containers/*.mcap "$out/fuzz_mcap/"
  cp "$data"/rosbag2/containers/*.db3 "$out/fuzz_rosbag2/"
  slice fuzz_ros1_bag robot_localization_head.bag "$data/rosbag/robot_localization_test1.bag" 60000
  python3 - "$data/rosbag2/nebula_vlp16/1673400471837873222_0.db3" "$out/fuzz_rosbag2/nebula_cut.db3" <<'EOF'
import shutil, sqlite3, struct, sys
shutil.copy(sys.argv[1], sys.argv[2])
db = sqlite3.connect(sys.argv[2])
first = db.execute('select id, data from messages order by timestamp limit 1').fetchone()
db.execute('delete from messages where id != ?', (first[0],))
b = first[1]
# CDR VelodyneScan: 4-byte encapsulation, header (stamp 8, frame_id string), packets (uint32 count, then
# each 4-byte aligned: stamp 8, data 1206).
o = 4 + 8
o += 4 + struct.unpack_from('<I', b, o)[0]
o = (o + 3) & ~3
count = struct.unpack_from('<I', b, o)[0]
packets = o + 4
size = 8 + 1206
keep = 20
def packet_end(k):
    p = packets
    for _ in range(k):
        p = (p + 3) & ~3
        p += size
    return p
cut = b[:o] + struct.pack('<I', keep) + b[packets:packet_end(keep)]
db.execute('update messages set data = ? where id = ?', (cut, first[0]))
db.commit()
db.execute('vacuum')
db.close()
EOF
  messages "$out/fuzz_rosbag2/nebula_cut.db3"
  messages "$data/rosbag/robot_localization_test1.bag"
  # PCD: the ascii/binary header and the first points of the reference cloud; the calibration YAML.
  slice fuzz_pcd nebula_head.pcd "$data/velodyne/vlp16_1673400472138016708.pcd" 20000
  cp "$data/velodyne/VLP16_calibration.yaml" "$out/fuzz_pcd/"
  cp "$data/rosbag2/nebula_vlp16/metadata.yaml" "$out/fuzz_dataset_yaml/rosbag2_metadata.yaml"
else
  echo "make_seeds: no $data: no real seeds" >&2
fi

if [ -x "$cli" ]; then
  if [ ! -f "$sim/done" ]; then
    rm -rf "$sim" && mkdir -p "$sim"
    "$cli" simulate --out "$sim/campaign" --days 1 --threads 1 --route-length 40 >"$sim/simulate.log" 2>&1
    day=$sim/campaign/day-01
    mkdir -p "$sim/tiny" && cp "$day"/*.yaml "$day"/*.csv "$sim/tiny/"
    head -c $((24 + 10 * (16 + 1248))) "$day/lidar.pcap" >"$sim/tiny/lidar.pcap"
    for f in wheel_speeds:6 imu:21 gps:2 true_pose:6; do head -"${f#*:}" "$day/${f%:*}.csv" >"$sim/tiny/${f%:*}.csv"; done
    start=$(sed -n 's/^start_time_unix_s: *//p' "$sim/tiny/dataset.yaml")
    sed -i "s/^end_time_unix_s: .*/end_time_unix_s: $start.1/" "$sim/tiny/dataset.yaml"
    "$cli" export --dataset "$sim/tiny" --out "$sim/tiny.bag" >"$sim/export.log" 2>&1
    "$cli" export --dataset "$sim/tiny" --out "$sim/tiny.mcap" >>"$sim/export.log" 2>&1
    "$cli" export --dataset "$sim/tiny" --lidar points --out "$sim/tiny_points.mcap" >>"$sim/export.log" 2>&1
    "$cli" build-map --dataset "$day" --out "$sim/map" --trajectory-out "$sim/trajectory.tum" \
      >"$sim/build_map.log" 2>&1
    touch "$sim/done"
  fi
  cp "$sim/tiny.bag" "$out/fuzz_ros1_bag/sim_tiny.bag"
  cp "$sim/tiny.mcap" "$out/fuzz_mcap/sim_tiny.mcap"
  cp "$sim/tiny_points.mcap" "$out/fuzz_mcap/sim_tiny_points.mcap"
  for r in "$sim/tiny.bag" "$sim/tiny.mcap" "$sim/tiny_points.mcap"; do messages "$r"; done
  cp "$sim/tiny/lidar.pcap" "$out/fuzz_pcap/sim_tiny.pcap"
  for f in wheel_speeds imu gps true_pose parked_vehicles; do cp "$sim/tiny/$f.csv" "$out/fuzz_csv/sim_$f.csv"; done
  cp "$sim/tiny/dataset.yaml" "$out/fuzz_dataset_yaml/sim_dataset.yaml"
  cp "$sim/campaign/manifest.yaml" "$out/fuzz_dataset_yaml/sim_manifest.yaml"
  cp "$sim/campaign/world/world.yaml" "$out/fuzz_world_yaml/sim_world.yaml"
  cp "$sim/campaign/world/fixed_structures.geojson" "$out/fuzz_geojson/sim_fixed_structures.geojson"
  cp "$sim/map/map.yaml" "$out/fuzz_map_yaml/sim_map.yaml"
  for f in $(find "$sim/map" -name '*.png' -size -60k | head -6); do
    cp "$f" "$out/fuzz_png/sim_$(basename "$(dirname "$f")")_$(basename "$f")"
  done
  slice fuzz_poses sim_trajectory.tum "$sim/trajectory.tum" 4000
  # The day's first data payload.
  head -c $((24 + 16 + 42 + 1206)) "$sim/tiny/lidar.pcap" | tail -c 1206 >"$out/fuzz_vlp16_packet/sim_data_packet"
else
  echo "make_seeds: no CLI at $cli: no simulated seeds" >&2
fi
for t in "$out"/*; do [ -n "$(ls -A "$t")" ] || echo "x" >"$t/empty"; done
for t in "$out"/*; do echo "$(basename "$t"): $(ls "$t" | wc -l) seeds, $(du -sk "$t" | cut -f1) kB"; done >&2
