#!/bin/bash
# Builds every fuzz/fuzz_*.cpp with libFuzzer, ASan and UBSan, standalone (not the CMake build):
#   fuzz/build.sh [target...]      -> $FUZZ_OUT (default /tmp/perennial_fuzz)/fuzz_<name>
# Needs Debian's clang-14 and libclang-rt-14-dev (libFuzzer's runtime: libclang_rt.fuzzer-x86_64.a).
# The library sources are compiled once into $FUZZ_OUT/libperennial_fuzz.a; an object is recompiled when
# its source or one of the headers it includes (the compiler's -MMD list) is newer. JOBS=N compiles in
# parallel (default 1: the machine is shared).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
bash "$root/scripts/install-deps.sh" --fuzz >&2
out=${FUZZ_OUT:-/tmp/perennial_fuzz}
CXX=${CXX:-clang++-14}
jobs=${JOBS:-1}
mkdir -p "$out/obj"
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
flags="-std=c++20 -O1 -g $san -I$root/src -I/usr/include/eigen3 -DPERENNIAL_VERSION=\"fuzz\""
rosbag="-isystem /usr/include/pluginlib -isystem /usr/include/class_loader -isystem /usr/include/rcpputils \
  -isystem /usr/include/rcutils -isystem /usr/include/ament_index_cpp"
# The libraries the CMake build links (CMakeLists.txt), bzip2 for the CARMEN .bz2 logs.
libs="-lfmt -lspdlog -lyaml-cpp -lpng -lz -lpcap -lGeographicLib -lsqlite3 -llz4 -lzstd -lbz2 -lrosbag_storage \
  -lroscpp_serialization -lrostime -lcpp_common -lconsole_bridge -lclass_loader -lboost_filesystem -lpthread"
# Every stage but localization and experiment (no parser there, and they are not needed by any target;
# objects of the archive are linked only when a target uses them).
sources=$(find "$root"/src/perennial/{core,io,evaluation,filter,map,mapping,matching,sensor,simulation} \
  -name '*.cpp' | sort)
stale() {  # stale <object>: missing, or older than its source or an included header
  local o=$1 d=${1%.o}.d
  [ -f "$o" ] && [ -f "$d" ] || return 0
  local f
  for f in $(sed -e 's/^[^:]*://' -e 's/\\$//' "$d"); do
    [ -e "$f" ] || return 0
    [ "$f" -nt "$o" ] && return 0
  done
  return 1
}
objs=()
pending=()
for f in $sources; do
  o="$out/obj/$(echo "${f#$root/}" | tr / _).o"
  objs+=("$o")
  # A file that failed to compile is retried only once it changed.
  if [ -f "$o.failed" ] && [ ! "$f" -nt "$o.failed" ]; then continue; fi
  if stale "$o"; then pending+=("$f"); fi
done
compile() {  # compile <source>
  local f=$1 o extra=""
  o="$out/obj/$(echo "${f#$root/}" | tr / _).o"
  case "$f" in *ros1_bag_reader.cpp) extra=$rosbag ;; esac
  echo "compile ${f#$root/}" >&2
  # A file that does not compile with clang-14 (e.g. a lambda capturing a structured binding, C++20 that
  # clang supports from 16 on) is left out with a warning: a target needing it fails to link, naming it.
  if ! $CXX $flags -fsanitize=fuzzer-no-link $extra -MMD -MF "${o%.o}.d" -c "$f" -o "$o" 2>"$o.err"; then
    cat "$o.err" >&2
    rm -f "$o"
    touch "$o.failed"
    echo "build.sh: warning: ${f#$root/} left out of the fuzz library (does not compile with $CXX)" >&2
  fi
  rm -f "$o.err"
  [ ! -f "$o" ] || rm -f "$o.failed"
}
export -f compile
export CXX flags rosbag root out
if [ ${#pending[@]} -gt 0 ]; then
  printf '%s\n' "${pending[@]}" | xargs -P "$jobs" -I{} bash -c 'compile "$1"' _ {}
fi
if [ ${#pending[@]} -gt 0 ] || [ ! -f "$out/libperennial_fuzz.a" ]; then
  rm -f "$out/libperennial_fuzz.a"
  present=()
  for o in "${objs[@]}"; do [ -f "$o" ] && present+=("$o"); done
  ar rcs "$out/libperennial_fuzz.a" "${present[@]}"
fi
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=($(cd "$here" && ls fuzz_*.cpp | sed 's/\.cpp$//'))
for t in "${targets[@]}"; do
  t=${t%.cpp}
  if [ -f "$out/$t" ] && [ "$out/$t" -nt "$out/libperennial_fuzz.a" ] && [ "$out/$t" -nt "$here/$t.cpp" ] &&
    [ "$out/$t" -nt "$here/fuzz_common.hpp" ]; then
    continue
  fi
  echo "link $t" >&2
  $CXX $flags -fsanitize=fuzzer -I"$here" "$here/$t.cpp" "$out/libperennial_fuzz.a" $libs -o "$out/$t"
done
# The seed maker of fuzz_ros_messages (make_seeds.sh), a plain program.
if [ ! -f "$out/extract_messages" ] || [ "$out/extract_messages" -ot "$out/libperennial_fuzz.a" ] ||
  [ "$out/extract_messages" -ot "$here/extract_messages.cpp" ]; then
  echo "link extract_messages" >&2
  $CXX $flags -fsanitize=fuzzer-no-link "$here/extract_messages.cpp" "$out/libperennial_fuzz.a" $libs \
    -o "$out/extract_messages"
fi
