#!/usr/bin/env bash
# The README's test command: installs the dependencies, builds the CLI and the whole test suite (optimised)
# and runs every test. The benchmarks are not built here (they are built and run by their own commands);
# the sanitizer suite is scripts/sanitizers.sh, which CI runs after this one (.ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs" --target perennial_cli perennial_tests
ctest --preset release
