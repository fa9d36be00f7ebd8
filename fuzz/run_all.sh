#!/bin/bash
# fuzz/run_all.sh SECONDS [target...]: builds the fuzz targets, makes the seed corpora, runs each target for
# SECONDS (one at a time, -jobs=1) and prints target, executions, coverage (cov/ft) and crashes. Crash, leak
# and timeout reproducers land in $FUZZ_OUT/artifacts/<target>/; replay one with
#   $FUZZ_OUT/fuzz_<target> <file>    and turn it into a GoogleTest regression test.
set -uo pipefail
seconds=${1:?usage: run_all.sh SECONDS [target...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
out=${FUZZ_OUT:-/tmp/perennial_fuzz}
export FUZZ_OUT=$out
"$here/build.sh" "$@" || exit 1
"$here/make_seeds.sh"
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=($(cd "$here" && ls fuzz_*.cpp | sed 's/\.cpp$//'))
printf '%-20s %12s %8s %8s %8s %s\n' target executions cov ft crashes artifacts > "$out/summary.txt"
for t in "${targets[@]}"; do
  t=${t%.cpp}
  mkdir -p "$out/artifacts/$t" "$out/corpus/$t"
  log="$out/$t.log"
  "$out/$t" -max_total_time="$seconds" -jobs=1 -workers=1 -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$out/artifacts/$t/" "$out/corpus/$t" > "$log" 2>&1
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  crashes=$(ls "$out/artifacts/$t" | wc -l)
  printf '%-20s %12s %8s %8s %8s %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$crashes" \
    "$(ls "$out/artifacts/$t" | head -3 | tr '\n' ' ')" >> "$out/summary.txt"
done
cat "$out/summary.txt"
