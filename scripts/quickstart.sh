#!/usr/bin/env bash
# Installs the dependencies, builds (release) and runs the main job: the paper's experiment on the
# embedded default (a simulated parking lot over 23 days, three cases). Output in out/experiment/.
# Extra arguments go to `perennial experiment` (e.g. --days 5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/perennial experiment --out out/experiment "$@"
echo "open out/experiment/report/index.html"
