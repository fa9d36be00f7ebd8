#!/bin/bash
# fuzz/run_all.sh SECONDS [target[=SECONDS]...]: builds the fuzz targets, makes the seed corpora, runs each
# target (all by default) for SECONDS, one after the other in one process each (one core: no -jobs), with
# -rss_limit_mb=2048 and -timeout=10 s per input, and prints a table: target, executions, exec/s, cov, ft
# (libFuzzer's final coverage counters), run time and the crash / timeout / OOM reproducers found.
# Reproducers land in $FUZZ_OUT/artifacts/<target>/; replay one with  $FUZZ_OUT/<target> FILE  and turn it
# into a GoogleTest regression test. A crash stops that target's run (libFuzzer's default).
set -uo pipefail
seconds=${1:?usage: run_all.sh SECONDS [target[=SECONDS]...]}
shift
here=$(cd "$(dirname "$0")" && pwd)
out=${FUZZ_OUT:-/tmp/perennial_fuzz}
export FUZZ_OUT=$out
args=("$@")
[ ${#args[@]} -gt 0 ] || args=($(cd "$here" && ls fuzz_*.cpp | sed 's/\.cpp$//'))
names=()
for a in "${args[@]}"; do names+=("${a%%=*}"); done
"$here/build.sh" "${names[@]}" || exit 1
"$here/make_seeds.sh" || exit 1
summary=$out/summary.txt
header=$(printf '%-20s %11s %8s %6s %7s %6s %7s %8s %5s' target executions exec/s cov ft time_s crashes timeouts ooms)
echo "$header" | tee "$summary"
for a in "${args[@]}"; do
  t=${a%%=*}
  t=${t%.cpp}
  s=$seconds
  [ "$a" != "${a#*=}" ] && s=${a#*=}
  mkdir -p "$out/artifacts/$t" "$out/corpus/$t"
  log=$out/$t.log
  stamp=$out/artifacts/$t/.start
  touch "$stamp"
  start=$(date +%s.%N)
  # No -max_len: libFuzzer takes it from the corpus' largest seed (64 kB at most, make_seeds.sh).
  # -close_fd_mask=3: the parsers' warnings (spdlog, stderr) would fill the log; libFuzzer and the
  # sanitizers keep writing to a duplicate of stderr.
  "$out/$t" -max_total_time="$s" -timeout=10 -rss_limit_mb=2048 \
    -close_fd_mask=3 -print_final_stats=1 -artifact_prefix="$out/artifacts/$t/" "$out/corpus/$t" >"$log" 2>&1
  end=$(date +%s.%N)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  count() { find "$out/artifacts/$t" -maxdepth 1 -name "$1*" -newer "$stamp" | wc -l; }  # this run's
  crashes=$(($(count crash-) + $(count leak-) + $(count deadly-)))
  printf '%-20s %11s %8s %6s %7s %6.0f %7s %8s %5s\n' "$t" "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" \
    "$(awk "BEGIN { print $end - $start }")" "$crashes" "$(count timeout-)" "$(count oom-)" | tee -a "$summary"
done
echo "reproducers: $out/artifacts/<target>/, logs: $out/<target>.log, table: $summary"
