#!/usr/bin/env bash
# The reward-free planners end to end (issue 5, docs/socialnav.md,
# docs/genplan.md, docs/perception.md): builds hindsight, trains the VQ-VAE
# social-navigation planner and the CVAE perception planner on the rule-based
# generators' 10 000 demonstrations, runs the paper's three qualitative
# deployments, a batch of random ones and the real pedestrian tracks of
# $HINDSIGHT_DATA_DIR (the folder that holds citr/ and eth_ucy/; the old
# REAL_TRACKS is accepted too; docs/socialnav.md, "The real-data folder")
# through the hardware path, scores them by generalized regret (KDE box
# integrals, Bayes), renders Figure-3 style SVGs, and runs the four
# perception-failure deployments. Results land in out/socialnav (override
# with OUT=dir). Without the data folder the real tracks are skipped, with one
# line, and everything else runs.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
data_var=HINDSIGHT_DATA_DIR
data="${HINDSIGHT_DATA_DIR:-}"
if [[ -z "$data" && -n "${REAL_TRACKS:-}" ]]; then data_var=REAL_TRACKS data="$REAL_TRACKS"; fi
data_doc='docs/socialnav.md, "The real-data folder"'
real=""
if [[ -z "$data" ]]; then
  echo "socialnav.sh: the real pedestrian tracks are skipped: HINDSIGHT_DATA_DIR is not set" \
    "(the folder that holds citr/ and eth_ucy/; $data_doc)" >&2
elif [[ ! -d "$data/citr" || ! -d "$data/eth_ucy" ]]; then
  echo "socialnav.sh: the real pedestrian tracks are skipped: $data_var=$data has no citr/" \
    "and eth_ucy/ folders ($data_doc)" >&2
else
  real="$(cd "$data" && pwd)"  # absolute: the job runs in the output folder
fi
source "$here/job.sh"
job_start out/socialnav
run train-vqvae --out vqvae.pt --seed 0
run train-cvae --out cvae.pt --seed 0
rm -f socialnav.db
run socialnav simulate --planner vqvae:vqvae.pt --cases --out socialnav.db
run socialnav simulate --planner vqvae:vqvae.pt --random 200 --seed 1 --out socialnav.db
if [[ -n "$real" ]]; then
  run socialnav simulate --planner vqvae:vqvae.pt --tracks "$real/citr" --out socialnav.db
  run socialnav simulate --planner vqvae:vqvae.pt --tracks "$real/eth_ucy" --interpolation linear \
    --out socialnav.db
fi
run socialnav score socialnav.db --planner vqvae:vqvae.pt --out scores.csv --steps steps.csv
run socialnav render socialnav.db --scene nominal,harmless-misprediction,close-proximity \
  --planner vqvae:vqvae.pt --out figure3.svg
run perception --planner cvae:cvae.pt --out perception.csv --steps perception-steps.csv \
  --figure perception.svg
