#!/usr/bin/env bash
# Scale-out of `hindsight simulate` and `hindsight score` over MPI ranks
# (docs/benchmarks.md, "Across machines"): the default suite of $SCENES
# (960) scenes simulated with 1 rank x 1 thread, 1 rank x 2 threads and
# 2 ranks x 1 thread, then scored the same three ways; checks that every
# run writes the same bytes, and prints the measured per-scene costs and the
# model of a cluster run they give (scenes per second at 64 ranks, and the
# rank count where rank 0's gathering becomes the limit).
#   bench/scale_out.sh [workdir]        (default /tmp/hindsight-scale)
#   SCENES=96 REPEATS=1 bench/scale_out.sh
# The stores are ~3 MB a scene (2.9 GB for 960); the workdir holds two at a
# time. On a slow disk the store's commit per scene (an fsync) and the
# kernel's write-back of 3 GB take time and CPU from the run: a workdir on
# tmpfs (/dev/shm/...) measures the computation alone (docs/benchmarks.md).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
hs="$repo/build/default/bin/hindsight"
[[ -x "$hs" && -x "$repo/build/default/bin/hindsight-mpi" ]] ||
  "$repo/scripts/setup.sh" default --target hindsight
command -v mpirun >/dev/null || { echo "scale_out: needs mpirun (Debian openmpi-bin)" >&2; exit 2; }
# mpirun refuses root without these; two ranks on two cores is not oversubscribed,
# but a container may report fewer slots.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
scenes=${SCENES:-960}
repeats=${REPEATS:-3}
work="${1:-/tmp/hindsight-scale}"
mkdir -p "$work"
cd "$work"

now() { date +%s.%N; }
# launch RANKS THREADS hindsight-args...: the command line for that layout.
launch() {
  local ranks=$1 threads=$2
  shift 2
  if ((ranks == 1)); then "$hs" "$@" --threads "$threads"; else
    mpirun -np "$ranks" "$hs" "$@" --threads "$threads"; fi
}

echo "== simulate: $scenes scenes of the default suite (20 s each), predictor idm"
declare -A sim_wall sim_line
for layout in "1 1" "1 2" "2 1"; do
  read -r ranks threads <<<"$layout"
  out="sim_${ranks}x${threads}.db"
  rm -f "$out"
  t0=$(now)
  line=$(launch "$ranks" "$threads" simulate --scenes "$scenes" --quiet --out "$out" 2>&1 | tail -1)
  t1=$(now)
  sim_wall[$layout]=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }')
  sim_line[$layout]="$line"
  printf "%d rank(s) x %d thread(s): wall %7.2f s  %6.1f scenes/s   | %s\n" "$ranks" "$threads" \
    "${sim_wall[$layout]}" "$(awk -v s="$scenes" -v w="${sim_wall[$layout]}" 'BEGIN { print s / w }')" \
    "$(sed -E 's/.*planner/planner/' <<<"$line")"
  if [[ "$out" != sim_1x1.db ]]; then  # the same bytes as one thread's, then gone
    cmp sim_1x1.db "$out" && echo "   $out: byte-identical to sim_1x1.db" && rm -f "$out"
  fi
done
echo "stores: byte-identical ($(du -m sim_1x1.db | cut -f1) MB each)"

echo "== score: the store of $scenes scenes, median of $repeats runs, table and per-replan table"
cat sim_1x1.db >/dev/null  # the page cache holds it: we measure scoring, not the disk
declare -A score_wall
for layout in "1 1" "1 2" "2 1"; do
  read -r ranks threads <<<"$layout"
  walls=()
  for ((i = 0; i < repeats; i++)); do
    t0=$(now)
    launch "$ranks" "$threads" score sim_1x1.db --quiet --out "score_${ranks}x${threads}.csv" \
      --steps "steps_${ranks}x${threads}.json" 2>/dev/null
    t1=$(now)
    walls+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.4f", b - a }')")
  done
  score_wall[$layout]=$(printf "%s\n" "${walls[@]}" | sort -g | awk '{ w[NR] = $1 }
    END { print (NR % 2) ? w[(NR + 1) / 2] : (w[NR / 2] + w[NR / 2 + 1]) / 2 }')
  printf "%d rank(s) x %d thread(s): wall %7.3f s  %8.1f scenes/s\n" "$ranks" "$threads" \
    "${score_wall[$layout]}" "$(awk -v s="$scenes" -v w="${score_wall[$layout]}" 'BEGIN { print s / w }')"
done
cmp score_1x1.csv score_1x2.csv && cmp score_1x1.csv score_2x1.csv &&
  cmp steps_1x1.json steps_1x2.json && cmp steps_1x1.json steps_2x1.json &&
  echo "tables: byte-identical"

echo "== model of a cluster run (R ranks x 1 thread, from the costs measured above)"
# simulate: rank 0 simulates its share and decodes + writes every scene (a thread of
#   its own receives them meanwhile):
#   wall(R) = S (c / R + w),  c = one scene on one thread, w = rank 0's time per scene
#   (decoded and written to the store; the transfer itself is not counted) -> the gather limits when c / R < w.
# score: each rank reads its block from the shared store and scores it; rank 0
#   gathers rows of a few kB: the limit is the shared file system's read bandwidth.
# c: thread-seconds per scene with both cores busy (the 1 rank x 2 threads run,
# its store writes left out), how a cluster node runs; on this VM a lone
# thread's speed varies by half from run to run, two busy ones by a few %.
w2=$(sed -E 's/.*writing scenes ([0-9.]+) s.*/\1/' <<<"${sim_line["1 2"]}")
c=$(awk -v w="${sim_wall["1 2"]}" -v x="$w2" -v s="$scenes" 'BEGIN { print (2 * w - x) / s }')
w=$(sed -E 's/.*decoding and writing scenes ([0-9.]+) s.*/\1/' <<<"${sim_line["2 1"]}")
mb=$(sed -E 's/.*\(([0-9.]+) MB received\).*/\1/' <<<"${sim_line["2 1"]}")
received=$(( scenes / 2 ))  # rank 1 of 2 owns the odd scenes
store_mb=$(du -m sim_1x1.db | cut -f1)
row_kb=$(awk -v a="$(stat -c %s score_1x1.csv)" -v b="$(stat -c %s steps_1x1.json)" -v s="$scenes" \
  'BEGIN { printf "%.2f", (a + b) / s / 1000 }')
cs=$(awk -v w="${score_wall["1 1"]}" -v s="$scenes" 'BEGIN { print w / s }')
awk -v c="$c" -v w="$w" -v s="$scenes" -v mb="$mb" -v n="$received" -v store="$store_mb" \
  -v row="$row_kb" -v cs="$cs" 'BEGIN {
  wps = w / s  # rank 0 receives about half the scenes at 2 ranks; w is its time for all
  printf "simulate: c = %.1f ms per scene per thread (two busy threads, store writes left out); rank 0 spent %.2f ms per scene decoding and writing it\n", 1000 * c, 1000 * wps
  printf "          %.2f MB per scene on the wire (%d scenes received at 2 ranks)\n", mb / n, n
  for (r = 2; r <= 64; r *= 2) printf "          %2d ranks: %7.1f scenes/s predicted (%4.1fx one thread)\n", r, 1 / (c / r + wps), c / (c / r + wps)
  printf "          the gather limits beyond c / w = %.0f ranks: at most %.0f scenes/s (%.0f MB/s into rank 0)\n", c / wps, 1 / wps, mb / n / wps
  printf "score:    %.2f ms per scene per thread; %.1f MB of store read per scene; %.2f kB of rows per scene gathered\n", 1000 * cs, store / s, row
  printf "          64 ranks: %.0f scenes/s if the shared file system delivers %.1f GB/s; the gather then moves %.1f MB/s\n", 64 / cs, 64 / cs * store / s / 1000, 64 / cs * row / 1000
}'
