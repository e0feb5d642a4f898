#!/usr/bin/env bash
# The numbers of docs/monitor.md: simulates two default-suite deployments of
# 480 scenes each (IDM predictor; suite seeds 1 and 2, so the held-out scenes
# are other scenes), trains the runtime monitor on the first, evaluates it on
# the second (AUROC / AUPRC / lead time against TRFD and the ADE proxies), the
# feature ablations of the page, and the report page with its section.
# HINDSIGHT=path/to/hindsight uses that binary instead of building
# build/default; results land in out/monitor (OUT=dir overrides it). Rerunning
# resumes: the stores already there are kept.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -n "${HINDSIGHT:-}" ]]; then
  hs="$(cd "$(dirname "$HINDSIGHT")" && pwd)/$(basename "$HINDSIGHT")"
else
  "$repo/scripts/setup.sh" default --target hindsight
  hs="$repo/build/default/bin/hindsight"
fi
out="${OUT:-$repo/out/monitor}"
mkdir -p "$out"
cd "$out"
run() {
  echo "== hindsight $*"
  local start=$SECONDS
  "$hs" "$@"
  echo "   ($((SECONDS - start)) s)"
}
run simulate --suite default --scenes 480 --seed 1 --predictor idm --out train.db --quiet
run simulate --suite default --scenes 480 --seed 2 --predictor idm --out heldout.db --quiet
run monitor train train.db --out model.json
run monitor eval heldout.db --model model.json --out eval.json
# Ablations: which features carry the signal.
gap=min_gap_m,min_gap_likely_m,ttc_s
rest=cand_reward_std,pred_regret,pred_p_exec,pred_grm,mode_entropy,endpoint_spread_m
rest+=,predicted_reward_std,predicted_reward_mean,runtime_ade_m,recent_ade_m,ego_speed_mps,humans
for features in "$rest" "$gap" pred_regret,pred_p_exec,pred_grm,cand_reward_std; do
  run monitor train train.db --features "$features" --out "model-$features.json" > /dev/null
  run monitor eval heldout.db --model "model-$features.json" --bootstrap 200 | grep -E "^ *monitor|AUROC"
done
run score heldout.db --out heldout-scores.csv --quiet
run report heldout.db --scores heldout-scores.csv --monitor eval.json --no-renders --out report.html
echo "monitor.sh: results in $out (model.json, eval.json, report.html)"
