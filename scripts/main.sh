#!/usr/bin/env bash
# The main job on built-in defaults: builds hindsight, simulates the default
# 96-scene driving suite in closed loop (tree planner + IDM-rollout predictor
# against reactive deployment traffic), scores every scene, mines the
# high-regret failure set, compares the metrics' failure sets and renders the
# top-3 GRM scenes and the scenes only one metric flags. Results land in out/
# (override with OUT=dir). Rerunning resumes: scenes already in out/deploy.db
# are kept (delete it to start over).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/job.sh"
job_start out
mkdir -p renders
run simulate --suite default --scenes 96 --predictor idm --out deploy.db
run score deploy.db --out scores.csv --steps steps.csv --quiet
run mine scores.csv --metric grm --top 20 --out failures.txt
run compare scores.csv --top 20 --only grm-rm --only rm-grm --only ade-grm-rm | tee compare.txt
# The three highest-GRM scenes: a strip of each one's three worst replans,
# and the worst one as an animated page.
rank=0
for scene in $(head -n 3 failures.txt); do
  rank=$((rank + 1))
  run render deploy.db --scene "$scene" --out "renders/grm-top$rank-$scene.svg"
done
run render deploy.db --scene "$(head -n 1 failures.txt)" --out "renders/grm-top1.html"
# One scene from each "only one metric flags it" list: the regret-only ones at
# their highest-GRM replan, the ADE-only one at its highest-ADE replan.
for only in grm-rm rm-grm ade-grm-rm; do
  scene="$(sed -n "s/^$only ([0-9]*): *//p" compare.txt | awk '{print $1}')"
  [[ -n "$scene" ]] || continue
  if [[ "$only" == ade-* ]]; then
    step="$(awk -F, -v s="$scene" '$1 == s && $9 != "" && ($9 + 0 > best || !n) {best = $9 + 0; st = $3; n = 1}
                                    END {print st}' steps.csv)"
    run render deploy.db --scene "$scene" --step "$step" --out "renders/only-$only-$scene.svg"
  else
    run render deploy.db --scene "$scene" --top 1 --out "renders/only-$only-$scene.svg"
  fi
done
echo "main: results in $out (deploy.db, scores.csv, steps.csv, failures.txt, compare.txt, renders/)"
