#!/bin/bash
# Builds every fuzz/fuzz_*.cpp with libFuzzer, ASan and UBSan, standalone (not the CMake build):
#   fuzz/build.sh [target...]      -> $FUZZ_OUT (default /tmp/perennial_fuzz)/fuzz_<name>
# Needs Debian's clang-14 and libclang-rt-14-dev (libFuzzer's runtime: libclang_rt.fuzzer-x86_64.a).
# The library sources are compiled once (objects reused while newer than their sources and headers).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
bash "$root/scripts/install-deps.sh" --fuzz >&2
out=${FUZZ_OUT:-/tmp/perennial_fuzz}
CXX=${CXX:-clang++-14}
mkdir -p "$out/obj"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
flags="-std=c++20 -O1 -g $san -I$root/src -I/usr/include/eigen3 -DPERENNIAL_VERSION=\"fuzz\" \
  -DPERENNIAL_SHARE_DIR=\"$root/share/perennial\""
rosbag="-isystem /usr/include/pluginlib -isystem /usr/include/class_loader -isystem /usr/include/rcpputils \
  -isystem /usr/include/rcutils -isystem /usr/include/ament_index_cpp"
libs="-lfmt -lspdlog -lyaml-cpp -lpng -lz -lpcap -lGeographicLib -lsqlite3 -llz4 -lzstd -lrosbag_storage \
  -lroscpp_serialization -lrostime -lcpp_common -lconsole_bridge -lclass_loader -lboost_filesystem -lpthread"
# The stages the parsers live in (and what they call).
sources=$(ls "$root"/src/perennial/{core,io,evaluation,map,mapping,sensor}/*.cpp \
  "$root"/src/perennial/sensor/*/*.cpp "$root"/src/perennial/filter/*.cpp 2>/dev/null)
newest_header=$(find "$root/src" -name '*.hpp' -printf '%T@\n' | sort -n | tail -1)
objs=()
for f in $sources; do
  o="$out/obj/$(echo "${f#$root/}" | tr / _).o"
  if [ ! -f "$o" ] || [ "$f" -nt "$o" ] || [ "$(stat -c %Y "$o")" -lt "${newest_header%.*}" ]; then
    extra=""
    case "$f" in *ros1_bag_reader.cpp) extra=$rosbag ;; esac
    echo "compile ${f#$root/}" >&2
    $CXX $flags -fsanitize=fuzzer-no-link $extra -c "$f" -o "$o"
  fi
  objs+=("$o")
done
rm -f "$out/libperennial_fuzz.a"
ar rcs "$out/libperennial_fuzz.a" "${objs[@]}"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=($(cd "$here" && ls fuzz_*.cpp | sed 's/\.cpp$//'))
for t in "${targets[@]}"; do
  t=${t%.cpp}
  echo "link $t" >&2
  $CXX $flags -fsanitize=fuzzer -I"$here" "$here/$t.cpp" "$out/libperennial_fuzz.a" $libs -o "$out/$t"
done
