#!/usr/bin/env bash
# The reward-free planners end to end (issue 5, docs/socialnav.md,
# docs/genplan.md, docs/perception.md): builds hindsight, trains the VQ-VAE
# social-navigation planner and the CVAE perception planner on the rule-based
# generators' 10 000 demonstrations, runs the paper's three qualitative
# deployments, a batch of random ones and the real pedestrian tracks of
# ../shared/data/real through the hardware path, scores them by generalized
# regret (KDE box integrals, Bayes), renders Figure-3 style SVGs, and runs the
# four perception-failure deployments. Results land in out/socialnav (override
# with OUT=dir).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
real="${REAL_TRACKS:-$here/../../shared/data/real}"
source "$here/job.sh"
job_start out/socialnav
run train-vqvae --out vqvae.pt --seed 0
run train-cvae --out cvae.pt --seed 0
rm -f socialnav.db
run socialnav simulate --planner vqvae:vqvae.pt --cases --out socialnav.db
run socialnav simulate --planner vqvae:vqvae.pt --random 200 --seed 1 --out socialnav.db
run socialnav simulate --planner vqvae:vqvae.pt --tracks "$real/citr" --out socialnav.db
run socialnav simulate --planner vqvae:vqvae.pt --tracks "$real/eth_ucy" --interpolation linear \
  --out socialnav.db
run socialnav score socialnav.db --planner vqvae:vqvae.pt --out scores.csv --steps steps.csv
run socialnav render socialnav.db --scene nominal,harmless-misprediction,close-proximity \
  --planner vqvae:vqvae.pt --out figure3.svg
run perception --planner cvae:cvae.pt --out perception.csv --steps perception-steps.csv \
  --figure perception.svg
