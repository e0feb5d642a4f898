#!/usr/bin/env bash
# The measurements of docs/fdr.md: the calibrated failure threshold (mine
# --reference --fdr) on the default driving suite. Simulates and scores the
# 96-scene deployment suite (as scripts/main.sh) and a 960-scene reference pool
# with the predictor's own `source` drivers, then
#   - mine --top 20 next to mine --reference --fdr q for q in 0.05, 0.1, 0.2;
#   - mine-check: 2000 random reference/test splits of the pool (global null),
#     planted deployment scenes (power, realised FDP), the deployment suite
#     against the whole pool (AvgReg and WstReg);
#   - what breaks exchangeability: a fresh source suite (the null that holds),
#     a lane_changes-only source suite (another template mix) and a source
#     suite driven with the cv predictor (another predictor), each against
#     the pool, with the share of p-values <= 0.05 / 0.1 / 0.2;
#   - the same with --by-template (each scene against its own template);
#   - the report page with the calibrated section.
# Results land in out/fdr (OUT=dir overrides it); HINDSIGHT=path uses that
# binary instead of building build/default (scripts/job.sh). Rerunning
# resumes: the stores already there are kept.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/job.sh"
job_start out/fdr
# Share of the p-values <= 0.05, 0.1, 0.2 in a --pvalues file (uniform under
# the null: 0.05, 0.1, 0.2 up to sampling).
calibration() {
  awk -F, 'NR > 4 && $3 != "" {n++; a += ($3 <= 0.05); b += ($3 <= 0.1); c += ($3 <= 0.2)}
           END {printf "   %s: m = %d, P(p <= 0.05) = %.3f, P(p <= 0.1) = %.3f, P(p <= 0.2) = %.3f\n",
                FILENAME, n, a / n, b / n, c / n}' "$1"
}

# grm_avg of a score table, all scenes and per template (the id before its
# last "-"): scenes, how many are exactly 0, median, 90th percentile, maximum.
templates() {
  echo "   $1: grm_avg by template (scenes, = 0, median, p90, max)"
  awk -F, 'NR > 2 && $3 != "" {t = $1; sub(/-[0-9]+$/, "", t); print "all", $3; print t, $3}' "$1" |
    sort -k1,1 -k2,2g |
    awk 'function flush() { if (n) printf "   %-14s %4d %4d %10.3g %10.3g %10.3g\n", key, n, z,
                                          v[int(n / 2) + 1], v[int(0.9 * n) + 1], v[n] }
         $1 != key {flush(); key = $1; n = 0; z = 0}
         {v[++n] = $2 + 0; z += ($2 + 0 == 0)}
         END {flush()}'
}

run simulate --suite default --scenes 96 --predictor idm --out deploy.db --quiet
run score deploy.db --out scores.csv --quiet
run simulate --suite default --scenes 960 --behavior source --predictor idm --seed 2 \
  --out source.db --quiet
run score source.db --out source-scores.csv --quiet

templates source-scores.csv
templates scores.csv

run mine scores.csv --metric grm --top 20 --out top20.txt
for q in 0.05 0.1 0.2; do
  run mine scores.csv --reference source-scores.csv --fdr "$q" --pvalues "p-$q.csv" \
    --out "fdr-$q.txt"
done

# Stratified by template: each scene against the 160 pool scenes of its template.
for q in 0.05 0.1 0.2; do
  run mine scores.csv --reference source-scores.csv --fdr "$q" --by-template \
    --pvalues "p-by-template-$q.csv" --out "fdr-by-template-$q.txt"
done
echo "   by template at q = 0.1, not in the top 20: $(comm -13 <(sort top20.txt) <(sort fdr-by-template-0.1.txt) | tr '\n' ' ')"
echo "   in the top 20, not by template at q = 0.1: $(comm -23 <(sort top20.txt) <(sort fdr-by-template-0.1.txt) | tr '\n' ' ')"

run mine-check source-scores.csv --deployment scores.csv --splits 2000 | tee check-avg.txt
run mine-check source-scores.csv --deployment scores.csv --splits 2000 --aggregate worst |
  tee check-wst.txt

# Exchangeability: three suites of source scenes (every one a non-failure).
run simulate --suite default --scenes 96 --behavior source --predictor idm --seed 5 \
  --out fresh-source.db --quiet
run score fresh-source.db --out fresh-source-scores.csv --quiet
run simulate --suite lane_changes --scenes 96 --behavior source --predictor idm --seed 4 \
  --out lane-changes-source.db --quiet
run score lane-changes-source.db --out lane-changes-source-scores.csv --quiet
run simulate --suite default --scenes 96 --behavior source --predictor cv --seed 5 \
  --out cv-source.db --quiet
run score cv-source.db --out cv-source-scores.csv --quiet
for t in fresh-source lane-changes-source cv-source; do
  templates "$t-scores.csv"
  run mine "$t-scores.csv" --reference source-scores.csv --fdr 0.2 --pvalues "p-$t.csv"
  calibration "p-$t.csv"
  run mine "$t-scores.csv" --reference source-scores.csv --fdr 0.2 --by-template \
    --pvalues "p-$t-by-template.csv"
  calibration "p-$t-by-template.csv"
done
calibration p-0.2.csv  # the deployment suite, for comparison
calibration p-by-template-0.2.csv
# The other way round: source scenes of the idm predictor against a cv reference.
run mine fresh-source-scores.csv --reference cv-source-scores.csv --fdr 0.2 \
  --pvalues p-fresh-vs-cv.csv
calibration p-fresh-vs-cv.csv

run report deploy.db --scores scores.csv --fdr p-0.1.csv --top 20 --out report/report.html
echo "fdr: results in $out (top20.txt, fdr-*.txt, p-*.csv, check-*.txt, report/report.html)"
