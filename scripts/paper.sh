#!/usr/bin/env bash
# Every table and figure of the paper in one run (docs/casestudy.md): builds
# hindsight, then into out/paper (override with OUT=dir):
#   driving/     the driving study with the IDM-rollout predictor: overlaps and
#                rank correlations of the metrics' failure sets (scripts/main.sh)
#   socialnav/   the social-navigation cases and the perception study
#                (scripts/socialnav.sh; its real pedestrian tracks come from
#                HINDSIGHT_DATA_DIR and are skipped, with one line, without it)
#   source.db, base.pt   200 source scenes and the learned base predictor trained
#                        on them (docs/casestudy.md: why 200, not 1000)
#   casestudy-96/        the fine-tuning case study, the paper's protocol (N = 96)
#   casestudy-480/       the powered variant (N = 480, 20 + 80 held out, 2 replicates;
#                        main methods only)
#   report.html          the page that shows all of it
# Every step resumes: rerunning skips what is done (delete a folder to redo it).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
paper="${OUT:-$repo/out/paper}"
mkdir -p "$paper"
start=$SECONDS
stage() { echo "== paper: $1 ($((SECONDS - start)) s so far)"; }

stage "driving study (IDM-rollout predictor)"
OUT="$paper/driving" bash "$here/main.sh"
stage "social navigation and perception"
OUT="$paper/socialnav" bash "$here/socialnav.sh"

source "$here/job.sh"
job_start out/paper
cd "$paper"
stage "the learned base predictor"
run simulate --behavior source --predictor cv --ego-noise 1 --no-replans --scenes 200 --seed 7 \
  --quiet --out source.db
run train-predictor --data source.db --out base.pt --resume
stage "case study, N = 96"
run casestudy --model base.pt --source-data source.db --out casestudy-96 \
  --title "N = 96 (the paper's protocol)"
stage "case study, N = 480 (powered)"
# The powered variant tests the main claims (Tables 1-2, High vs Random); the
# ablations and the intermediate doses are run at N = 96 only.
run casestudy --model base.pt --source-data source.db --out casestudy-480 --scenes 480 \
  --holdout-high 20 --holdout-low 80 --all-size 76 --replicates 2 --no-ablations --dose 0,20 \
  --title "N = 480 (powered: 20 + 80 held out)"
stage "report"
# On top: the driving study's store (the paper's overlap figure is the IDM
# predictor's), both case studies and the social-navigation and perception
# figures. Each case-study folder has its own report.html over the learned
# predictor's deployment.
run report driving/deploy.db --scores driving/scores.csv --casestudy casestudy-96 \
  --casestudy casestudy-480 --renders driving-renders \
  --figure "Social navigation (the paper's Figure 3): nominal, harmless misprediction and close proximity, scored by generalized regret over the VQ-VAE planner's samples=socialnav/figure3.svg" \
  --figure "Perception failures: the CVAE planner's generalized regret under four perception conditions=socialnav/perception.svg" \
  --out report.html
echo "paper: done in $((SECONDS - start)) s; open $paper/report.html"
