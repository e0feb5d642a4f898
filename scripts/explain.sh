#!/usr/bin/env bash
# The numbers of docs/explain.md: simulates the default 96-scene suite (IDM
# predictor), scores it with the per-replan table, explains every scene at its
# highest-GRM replan (log-based split and causal re-plan) and prints
#   1. one explained high-regret scene per template (a Markdown table),
#   2. how often the log-based top contributor is the causal one,
#   3. the distribution of top_share over the replans with RM > 0.
# HINDSIGHT=path/to/hindsight uses that binary instead of building
# build/default (scripts/job.sh); results land in out/explain (OUT=dir
# overrides it). Needs jq (installed when missing).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/job.sh"
job_start out/explain jq
run simulate --suite default --scenes 96 --predictor idm --out deploy.db --quiet
run score deploy.db --out scores.csv --steps steps.csv --quiet
run explain deploy.db --top 96 --json explain.json > explain.txt

echo "## 1. One high-regret scene per template (its highest-GRM scene, at its highest-GRM replan)"
echo
echo "| template | scene | step | GRM | RM | top contributor (log, share of RM) | GRM-dominant | responsible (causal) | its RM drop | all corrected: RM after | re-plan reproduced |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
jq -r '
  def r3: . * 1000 | round / 1000;
  .scenes | group_by(.template) | map(.[0]) | sort_by(-.grm) | .[] | . as $s
  | ([$s.causal.agents[] | select(.agent == $s.causal.top_agent)] | .[0]) as $c
  | "| \(.template) | \(.scene) | \(.step) | \(.grm | r3) | \(.rm | r3) | \(.top_agent // "none") (\(if .top_share then (.top_share * 100 | round | tostring) + " %" else "-" end)) | \(.grm_agent // "none") | \(.causal.top_agent // "none") | \(if $c then ($c.rm_drop | r3 | tostring) else "-" end) | \(.causal.all.rm | r3) | \(if .causal.reproduced then "yes" else "no" end) |"' explain.json

echo
echo "## 2. Log-based against causal responsible agent (the 96 highest-GRM replans)"
jq -r '
  def agree: map(select(.causal.top_agent == .top_agent)) | length;
  [.scenes[] | select(.rm > 0 and .causal != null and .causal.reproduced)] as $r
  | ($r | map(select(.causal.top_agent != null))) as $t
  | "replans with RM > 0 whose re-plan reproduced the log: \($r | length) (not reproduced: \([.scenes[] | select(.causal != null and (.causal.reproduced | not))] | length))",
    "  with a single correction that lowers RM (a causal top agent): \($t | length); the log top contributor is it in \($t | agree)",
    ( [[0, 0.2], [0.2, 0.5], [0.5, 0.8], [0.8, 1e9]][] as [$lo, $hi]
      | ($t | map(select(.top_share != null and .top_share >= $lo and .top_share < $hi))) as $b
      | "  top_share in [\($lo), \(if $hi > 1e8 then "inf" else $hi end)): \($b | length) replans, agree \($b | agree)" ),
    "  no single correction lowers RM: \($r | map(select(.causal.top_agent == null)) | length); correcting every agent within the radius at once removes all regret in \($r | map(select(.causal.all.rm == 0)) | length) of \($r | length)"' explain.json

echo
echo "## 3. top_share over every replan with RM > 0 (steps.csv; \$5 = rm, \$NF = top_share)"
awk -F, 'NR > 2 && $5 > 0 {
    n++
    if ($NF == "") none++; else if ($NF < 0.2) a++; else if ($NF < 0.5) b++;
    else if ($NF < 0.8) c++; else if ($NF <= 1) d++; else e++
  }
  END {
    printf "replans with RM > 0: %d\n", n
    printf "  no agent adds to RM (ego-only regret): %d (%.1f %%)\n", none, 100 * none / n
    printf "  top_share < 0.2: %d (%.1f %%)\n", a, 100 * a / n
    printf "  0.2 <= top_share < 0.5: %d (%.1f %%)\n", b, 100 * b / n
    printf "  0.5 <= top_share < 0.8: %d (%.1f %%)\n", c, 100 * c / n
    printf "  0.8 <= top_share <= 1: %d (%.1f %%)\n", d, 100 * d / n
    printf "  top_share > 1 (the ego-only terms favour the executed plan): %d (%.1f %%)\n", e, 100 * e / n
  }' steps.csv
