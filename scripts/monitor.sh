#!/usr/bin/env bash
# The numbers of docs/monitor.md: simulates two default-suite deployments of
# 480 scenes each (IDM predictor; suite seeds 1 and 2, so the held-out scenes
# are other scenes), trains the runtime monitor on the first, evaluates it on
# the second (AUROC / AUPRC / lead time against TRFD and the ADE proxies), the
# feature ablations of the page, and the report page with its section.
# HINDSIGHT=path/to/hindsight uses that binary instead of building
# build/default (scripts/job.sh); results land in out/monitor (OUT=dir
# overrides it). Rerunning resumes: the stores already there are kept.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/job.sh"
job_start out/monitor
run simulate --suite default --scenes 480 --seed 1 --predictor idm --out train.db --quiet
run simulate --suite default --scenes 480 --seed 2 --predictor idm --out heldout.db --quiet
run monitor train train.db --out model.json
run monitor eval heldout.db --model model.json --out eval.json
# Ablations: which features carry the signal.
gap=min_gap_m,min_gap_likely_m,ttc_s
rest=cand_reward_std,pred_regret,pred_p_exec,pred_grm,mode_entropy,endpoint_spread_m
rest+=,predicted_reward_std,predicted_reward_mean,runtime_ade_m,recent_ade_m,ego_speed_mps,humans
ablation=0
for features in "$rest" "$gap" pred_regret,pred_p_exec,pred_grm,cand_reward_std; do
  ablation=$((ablation + 1))
  echo "ablation $ablation: --features $features"
  run monitor train train.db --features "$features" --out "model-ablation-$ablation.json" > /dev/null
  run monitor eval heldout.db --model "model-ablation-$ablation.json" | grep -E "^ *monitor|AUROC"
done
run score heldout.db --out heldout-scores.csv --quiet
run report heldout.db --scores heldout-scores.csv --monitor eval.json --no-renders --out report.html
echo "monitor.sh: results in $out (model.json, eval.json, report.html)"
