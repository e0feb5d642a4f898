#!/usr/bin/env bash
# The learned predictor end to end (issue 4, docs/learned.md): builds
# hindsight, simulates 1000 `source` scenes (tree planner + constant velocity,
# the ego perturbed by OU noise), trains the ego-conditioned predictor on them,
# deploys it in closed loop on the 96-scene deployment suite, scores that, and
# prints the open-loop ADE / FDE table (cv, idm, learned) on the source
# validation scenes and on deployment scenes. Results land in out/learned
# (override with OUT=dir). Rerunning resumes every step (stores keep their
# scenes, training continues its checkpoint).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/job.sh"
job_start out/learned
# Training data: the stand-in for nuScenes (a suite seed other than the deployment's).
run simulate --behavior source --predictor cv --ego-noise 1 --no-replans --scenes 1000 --seed 7 \
  --quiet --out source.db
run train-predictor --data source.db --out base.pt --resume
# The shifted traffic, driven the way the source data was (isolates the drivers' shift) ...
run simulate --behavior deployment --predictor cv --ego-noise 1 --no-replans --scenes 96 --seed 1 \
  --quiet --out shift.db
# ... and the deployment proper: the learned predictor in the loop.
run simulate --behavior deployment --predictor learned:base.pt --scenes 96 --seed 1 --out deploy.db
run score deploy.db --out scores.csv --steps steps.csv --quiet
run mine scores.csv --metric grm --top 20 --out failures.txt
echo "== open-loop errors (m): source validation scenes"
run eval-predictor cv idm learned:base.pt --data source.db --split val | tee eval-source-val.txt
echo "== open-loop errors (m): deployment drivers, source-like ego"
run eval-predictor cv idm learned:base.pt --data shift.db | tee eval-shift.txt
echo "== open-loop errors (m): the learned deployment"
run eval-predictor cv idm learned:base.pt --data deploy.db | tee eval-deploy.txt
