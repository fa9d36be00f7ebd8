#!/bin/bash
# fuzz/test.sh TEST_FILE... [-- GTEST_ARGS]: compiles GoogleTest files of tests/ against the fuzz build's
# library ($FUZZ_OUT/libperennial_fuzz.a, ASan + UBSan, from build.sh) and runs them: checks a regression
# test without CMake. Tests reading ../shared/data or running the CLI get the paths tests/CMakeLists.txt gives.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
out=${FUZZ_OUT:-/tmp/perennial_fuzz}
CXX=${CXX:-clang++-14}
files=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do files+=("$1"); shift; done
[ $# -gt 0 ] && shift
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -fsanitize=fuzzer-no-link"
libs="-lgtest -lgtest_main -lfmt -lspdlog -lyaml-cpp -lpng -lz -lpcap -lGeographicLib -lsqlite3 -llz4 -lzstd -lbz2 \
  -lrosbag_storage -lroscpp_serialization -lrostime -lcpp_common -lconsole_bridge -lclass_loader -lboost_filesystem \
  -lpthread"
$CXX -std=c++20 -O1 -g -Wall -Wextra $san -I"$root/src" -I/usr/include/eigen3 -DPERENNIAL_VERSION=\"fuzz\" \
  -DPERENNIAL_SHARED_DATA_DIR=\"$root/../shared/data\" -DPERENNIAL_CLI_PATH=\"${PERENNIAL_CLI:-$root/build/release/perennial}\" \
  "${files[@]}" "$out/libperennial_fuzz.a" $libs -o "$out/tests"
"$out/tests" "$@"
