#!/usr/bin/env bash
# Whole-process closed-loop simulation speed of `hindsight simulate` on the
# default 96-scene suite (20 s each at 0.1 s, 40 replans per scene), for each
# predictor, on one thread and on all: wall time (median of REPEATS runs,
# default 3) and simulated scene-seconds per wall-second.
#   bench/sim_throughput.sh [workdir]      (default /tmp/hindsight-sim-bench)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
hs="${HS:-$repo/build/default/bin/hindsight}"  # HS=path/to/hindsight to time another build
[[ -x "$hs" ]] || "$repo/scripts/setup.sh" default
work="${1:-/tmp/hindsight-sim-bench}"
mkdir -p "$work"
cd "$work"
repeats=${REPEATS:-3}
threads_all=$(nproc)
printf '%-10s %-8s %10s %10s %16s\n' predictor threads median_s min_s scene_s_per_s
for predictor in cv idm; do
  for threads in 1 "$threads_all"; do
    walls=()
    for ((i = 0; i < repeats; i++)); do
      rm -f "sim-$predictor-$threads.db"
      t0=$(date +%s.%N)
      "$hs" simulate --predictor "$predictor" --threads "$threads" --quiet \
        --out "sim-$predictor-$threads.db" 2>/dev/null
      t1=$(date +%s.%N)
      walls+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')")
    done
    sorted=($(printf '%s\n' "${walls[@]}" | sort -g))
    median=${sorted[$((repeats / 2))]}
    printf '%-10s %-8s %10s %10s %16.1f\n' "$predictor" "$threads" "$median" "${sorted[0]}" \
      "$(awk -v m="$median" 'BEGIN { print 96 * 20 / m }')"
  done
done
