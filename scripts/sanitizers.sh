#!/usr/bin/env bash
# The whole test suite once more, built with AddressSanitizer + UndefinedBehaviorSanitizer (slower: CI runs
# it after scripts/test.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
cmake --preset asan >/dev/null
cmake --build --preset asan -j "$jobs"
ctest --preset asan
