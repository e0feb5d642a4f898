#!/usr/bin/env bash
# Long local fuzzing of every reader of outside data (docs/reliability.md,
# "Fuzzing"). Usage:
#   scripts/fuzz.sh [seconds-per-target [target ...]]
# (default 3600 s each, every target: deployment_json deployment_file
# socialnav_log score_table tracks store model_file). Builds the preset "fuzz" (clang,
# libFuzzer, ASan + UBSan), then runs the targets one after another, each on
# one core with the seed corpus of fuzz/corpus/<target> and the growing corpus
# kept in build/fuzz/fuzz/corpus/<target> (a rerun continues from it). A
# finding stops that target and is saved as build/fuzz/fuzz/findings/<target>-*;
# reproduce it with build/fuzz/fuzz/hindsight_fuzz_<target> <file>, and keep it
# as a regression input by copying it into fuzz/corpus/<target>/ (CI replays
# every seed) next to a unit test of the fix. Prints, per target, the
# executions, executions per second, edges covered and corpus size; exits 1
# when any target found something.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-3600}"
shift || true
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] ||
  { echo "fuzz.sh: seconds-per-target must be a positive integer, got '$seconds'" >&2; exit 2; }
targets=("$@")
((${#targets[@]})) || targets=(deployment_json deployment_file socialnav_log score_table tracks store model_file)
"$repo/scripts/setup.sh" fuzz clang libclang-rt-14-dev
bin="$repo/build/fuzz/fuzz"
logs="$bin/logs"
mkdir -p "$logs" "$bin/findings"
found=0
printf '%-16s %8s %12s %8s %8s %8s %s\n' target seconds executions exec/s edges corpus result
for t in "${targets[@]}"; do
  exe="$bin/hindsight_fuzz_$t"
  [[ -x "$exe" ]] || { echo "fuzz.sh: no target '$t' (no $exe)" >&2; exit 2; }
  mkdir -p "$bin/corpus/$t"
  dict=()
  [[ "$t" == tracks || "$t" == store || "$t" == model_file ]] || dict=(-dict="$repo/fuzz/json.dict")
  log="$logs/$t.log"
  result=ok
  if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$exe" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2560 -print_final_stats=1 \
      -artifact_prefix="$bin/findings/$t-" ${dict[@]+"${dict[@]}"} "$bin/corpus/$t" \
      "$repo/fuzz/corpus/$t" >"$log" 2>&1; then
    result="FINDING (see $log)"
    found=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  # Seconds it ran: libFuzzer's "Done N runs in S second(s)", or about
  # executions / rate when a finding stopped it.
  ran=$({ grep -o 'Done [0-9]* runs in [0-9]* second' "$log" || true; } | tail -1 | awk '{print $5}')
  if [[ -z "$ran" && -n "$runs" && "${rate:-0}" -gt 0 ]]; then ran="~$((runs / rate))"; fi
  edges=$({ grep -o 'cov: [0-9]*' "$log" || true; } | tail -1 | cut -d' ' -f2)
  corpus=$(find "$bin/corpus/$t" -type f | wc -l)
  printf '%-16s %8s %12s %8s %8s %8s %s\n' "$t" "${ran:-?}" "${runs:-?}" "${rate:-?}" \
    "${edges:-?}" "$corpus" "$result"
done
exit "$found"
