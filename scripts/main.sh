#!/usr/bin/env bash
# The main job on built-in defaults: builds hindsight, writes the example
# deployment store, scores every scene, mines the failure set and compares the
# metrics. Results land in out/ (override with OUT=dir).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/setup.sh" default
hs="$repo/build/default/bin/hindsight"
out="${OUT:-$repo/out}"
mkdir -p "$out"
cd "$out"
rm -f demo.db
echo "== hindsight example --out $out/demo.db"
"$hs" example --out demo.db
echo "== hindsight score demo.db --out scores.csv --steps steps.csv"
"$hs" score demo.db --out scores.csv --steps steps.csv
echo "== hindsight mine scores.csv --metric grm --top 0.25 --out failures.txt"
"$hs" mine scores.csv --metric grm --top 0.25 --out failures.txt
echo "== hindsight compare scores.csv --top 0.25"
"$hs" compare scores.csv --top 0.25
echo "main: results in $out (scores.csv, steps.csv, failures.txt)"
