#!/usr/bin/env bash
# Whole-process scoring throughput of `hindsight score STORE` (open, load,
# score, write the table), on the issue's synthetic store: 96 scenes x 40
# replans x 100 candidates x 30 steps x 12 humans = 1.38e8 evaluations.
# Prints evaluations per second per core on one thread and on all, and the
# peak memory for 24 and 96 scenes (it should not grow with the scene count:
# scoring streams scene by scene).
#   bench/score_throughput.sh [workdir]      (default /tmp/hindsight-bench)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
hs="$repo/build/default/bin/hindsight"
[[ -x "$hs" ]] || "$repo/scripts/setup.sh" default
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
run() {  # run STORE THREADS: the median wall time of $repeats runs (and min / max)
  local t0 t1 line walls=()
  for ((i = 0; i < repeats; i++)); do
    t0=$(date +%s.%N)
    line=$("$hs" score "$1" --quiet --threads "$2" --out "scores-$2.csv" 2>&1 >/dev/null | tail -1)
    t1=$(date +%s.%N)
    walls+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')")
  done
  local evals peak
  evals=$(sed -E 's/.* ([0-9.e+]+) evaluations \(.*/\1/' <<<"$line")
  peak=$(sed -E 's/.*peak memory ([0-9.]+) MiB.*/\1/' <<<"$line")
  printf "%s\n" "${walls[@]}" | sort -g | awk -v s="$1" -v t="$2" -v e="$evals" -v p="$peak" '
    { w[NR] = $1 }
    END {
      m = (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2
      printf "%-12s threads=%-2s wall median %.3f s (min %.3f, max %.3f, %d runs)  evaluations=%.3g  %.3g evals/s  %.3g evals/s/core  peak=%s MiB\n", s, t, m, w[1], w[NR], NR, e, e / m, e / m / t, p
    }'
}
cores=$(nproc)
run bench96.db 1
run bench96.db "$cores"
if cmp -s scores-1.csv "scores-$cores.csv"; then
  echo "scores identical on 1 and $cores threads"
else
  echo "scores DIFFER between 1 and $cores threads" >&2
  exit 1
fi
run bench24.db 1
echo "(machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))"
