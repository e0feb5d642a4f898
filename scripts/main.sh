#!/usr/bin/env bash
# The main job on built-in defaults: builds hindsight, simulates the default
# 96-scene driving suite in closed loop (tree planner + IDM-rollout predictor
# against reactive deployment traffic), scores every scene, mines the
# high-regret failure set, compares the metrics' failure sets and renders the
# top-GRM scene. Results land in out/ (override with OUT=dir). Rerunning
# resumes: scenes already in out/deploy.db are kept (delete it to start over).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$repo/scripts/setup.sh" default
hs="$repo/build/default/bin/hindsight"
out="${OUT:-$repo/out}"
mkdir -p "$out"
cd "$out"
run() {
  echo "== hindsight $*"
  "$hs" "$@"
}
run simulate --suite default --scenes 96 --predictor idm --out deploy.db
run score deploy.db --out scores.csv --steps steps.csv --quiet
run mine scores.csv --metric grm --top 20 --out failures.txt
run compare scores.csv --top 20
top="$(head -n 1 failures.txt)"
run render deploy.db --scene "$top" --out "top-grm.html"
run render deploy.db --scene "$top" --out "top-grm.svg"
echo "main: results in $out (deploy.db, scores.csv, steps.csv, failures.txt, top-grm.html/.svg)"
