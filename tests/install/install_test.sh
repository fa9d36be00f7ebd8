#!/bin/bash
# Installs the build tree into a temporary prefix, checks that no installed binary holds a path of the
# source or build tree, and builds and runs a separate project against it (static and shared library).
# usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(realpath "$1") source=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
for f in "$tmp/prefix/bin/perennial" "$tmp"/prefix/lib/libperennial.so.*; do
  for tree in "$source" "$build"; do
    if grep -q -a -F "$tree" "$f"; then
      echo "FAIL: $f holds the path $tree"; exit 1
    fi
  done
done
test -f "$tmp/prefix/share/perennial/plot_experiment.py" || { echo "FAIL: share/perennial not installed"; exit 1; }
test -f "$tmp/prefix/include/perennial/matching/matching_index.hpp" || { echo "FAIL: headers not installed"; exit 1; }
cmake -S "$source/tests/install/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer_static"
LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/consumer/consumer_shared"
"$tmp/prefix/bin/perennial" --version
