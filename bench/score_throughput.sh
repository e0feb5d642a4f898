#!/usr/bin/env bash
# Whole-process scoring throughput of `hindsight score STORE` (open, load,
# score, write the table), on the issue's synthetic store: 96 scenes x 40
# replans x 100 candidates x 30 steps x 12 humans = 1.38e8 evaluations.
# Prints, per reward precision and instruction set, the median wall time of
# $REPEATS runs on one thread and the evaluations per second; the default on
# every core; the peak memory for 24 and 96 scenes (it should not grow with
# the scene count: scoring streams scene by scene); and the NumPy reference
# (bench/score_reference.py, on the first 8 scenes: it is ~300x slower) on
# the same store in the same run, with the
# ratio and the largest difference of its rewards from hindsight's.
# Checks that every instruction set and thread count writes the same bytes.
#   bench/score_throughput.sh [workdir]      (default /tmp/hindsight-bench)
#   REPEATS=9 bench/score_throughput.sh      (default 5)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
hs="$repo/build/default/bin/hindsight"
[[ -x "$hs" ]] || "$repo/scripts/setup.sh" default --target hindsight
python=/usr/bin/python3
if ! "$python" -c "import numpy" 2>/dev/null; then
  echo "score_throughput: installing python3-numpy for the NumPy reference" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq --no-install-recommends python3-numpy >/dev/null
fi
work="${1:-/tmp/hindsight-bench}"
mkdir -p "$work"
cd "$work"
gen() {  # gen SCENES FILE
  "$hs" example --out "$2" --scenes "$1" --duration 19.9 --candidates 100 --horizon 30 \
    --humans 12 2>/dev/null
}
[[ -f bench96.db ]] || gen 96 bench96.db
[[ -f bench24.db ]] || gen 24 bench24.db
cat bench96.db bench24.db > /dev/null  # warm the page cache: we measure scoring, not the disk
repeats=${REPEATS:-5}
best_rate=0
run() {  # run LABEL STORE THREADS OUT [ENV=V] [score flags...]: median of $repeats runs
  local label="$1" store="$2" threads="$3" out="$4" env=() t0 t1 line walls=()
  shift 4
  if [[ "${1:-}" == *=* ]]; then env=("$1"); shift; fi
  for ((i = 0; i < repeats; i++)); do
    t0=$(date +%s.%N)
    line=$(env ${env[@]+"${env[@]}"} "$hs" score "$store" --quiet --threads "$threads" \
      --out "$out" "$@" 2>&1 >/dev/null | tail -1)
    t1=$(date +%s.%N)
    walls+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')")
  done
  local evals peak
  evals=$(sed -E 's/.* ([0-9.e+]+) evaluations \(.*/\1/' <<<"$line")
  peak=$(sed -E 's/.*peak memory ([0-9.]+) MiB.*/\1/' <<<"$line")
  printf "%s\n" "${walls[@]}" | sort -g | awk -v l="$label" -v s="$store" -v t="$threads" \
    -v e="$evals" -v p="$peak" '
    { w[NR] = $1 }
    END {
      m = (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2
      printf "%-17s %-11s threads=%-2s wall median %.3f s (min %.3f, max %.3f, %d runs)  %.3g evals/s  %.3g evals/s/core  peak=%s MiB\n", l, s, t, m, w[1], w[NR], NR, e / m, e / m / t, p
      printf "%.6g\n", e / m > "rate.txt"
    }'
}
same() {  # same A B WHAT
  if cmp -s "$1" "$2"; then echo "  $3: identical bytes"; else echo "  $3: DIFFER" >&2; exit 1; fi
}
isas=()
for isa in scalar avx2 avx512; do
  if HINDSIGHT_SIMD=$isa "$hs" score bench24.db --quiet --metrics rm 2>/dev/null; then isas+=("$isa"); fi
done
for isa in "${isas[@]}"; do
  run "float32 $isa" bench96.db 1 "scores-$isa.csv" "HINDSIGHT_SIMD=$isa"
  best_rate=$(cat rate.txt)
done
for isa in "${isas[@]}"; do same scores-scalar.csv "scores-$isa.csv" "float32 $isa vs scalar"; done
run "float64 (--exact)" bench96.db 1 scores-f64.csv --exact
repeats_saved=$repeats
repeats=1
run "reference" bench96.db 1 scores-ref.csv --reference
repeats=$repeats_saved
cores=$(nproc)
run "float32 default" bench96.db "$cores" "scores-all.csv"
same scores-scalar.csv scores-all.csv "1 thread vs $cores threads"
run "float32 default" bench24.db 1 scores-24.csv
"$hs" score bench96.db --quiet --threads "$cores" --steps steps.csv 2>/dev/null
ref=$("$python" "$repo/bench/score_reference.py" bench96.db --steps steps.csv --scenes 8)
echo "$ref"
numpy_rate=$(sed -nE 's/.*: ([0-9.e+]+) evaluations\/s.*/\1/p' <<<"$ref")
awk -v a="$best_rate" -v b="$numpy_rate" -v isa="${isas[-1]}" \
  'BEGIN { printf "float32 %s on one thread / NumPy reference: %.0fx\n", isa, a / b }'
echo "(machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"
