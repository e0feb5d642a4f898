#!/usr/bin/env python3
"""Score a deployment store, look at the regret, mine the failures, open the worst scene.

    python3 python/examples/score_store.py deploy.db [--top 0.25] [--out plots/]

The worked example of docs/python.md. With matplotlib installed it also saves
the GRM histogram and the GRM-vs-ADE scatter into --out; without it, it says so
and goes on.
"""

import argparse
import time
from pathlib import Path

import numpy as np

import hindsight as hs


def plot(scenes, out: Path) -> None:
    """The GRM histogram and GRM against ADE, one PNG each (needs matplotlib)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plots (pip install matplotlib for them)")
        return
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.hist(scenes["grm_avg"], bins=30)
    ax.set(xlabel="scene GRM (mean over replans)", ylabel="scenes")
    fig.savefig(out / "grm_hist.png", dpi=120, bbox_inches="tight")
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.scatter(scenes["ade_avg"], scenes["grm_avg"], s=12)
    ax.set(xlabel="ADE of the most likely mode (m)", ylabel="scene GRM")
    fig.savefig(out / "grm_vs_ade.png", dpi=120, bbox_inches="tight")
    print(f"plots: {out / 'grm_hist.png'}, {out / 'grm_vs_ade.png'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("store", type=Path, help="a store written by hindsight simulate / example / import")
    parser.add_argument("--top", default="0.25", help="fraction in (0, 1) or count of scenes to mine")
    parser.add_argument("--out", type=Path, default=Path("plots"), help="folder for the plots")
    args = parser.parse_args()

    # 1. Score every scene (and every replan), as `hindsight score` does.
    start = time.perf_counter()
    scenes, steps = hs.score(args.store, steps=True)
    seconds = time.perf_counter() - start
    print(f"scored {len(scenes['scene'])} scenes, {len(steps['scene'])} replans in {seconds:.2f} s")

    # 2. The regret distribution, and how little ADE says about it.
    grm = scenes["grm_avg"]
    print(f"scene GRM: mean {np.mean(grm):.4f}, median {np.median(grm):.4f}, max {np.max(grm):.4f}")
    print(f"worst single replan: GRM {np.nanmax(steps['grm']):.3f}")
    print(f"Spearman rank correlation of GRM and ADE over scenes: {hs.spearman(grm, scenes['ade_avg']):.2f}")
    plot(scenes, args.out)

    # 3. Mine the failures and compare the metrics' failure sets.
    mined = hs.mine(scenes, metric="grm", top=args.top)
    print(f"\nthe {len(mined['scene'])} highest-GRM scenes (of {mined.summary['num_scored']}):")
    for rank, scene, score in zip(mined["rank"], mined["scene"], mined["score"]):
        print(f"  {rank:2d}  {scene:20s} {score:.4f}")
    agreement = hs.compare(scenes, metrics=["grm", "rm", "ade", "trfd"], top=args.top)
    row = dict(zip(agreement["metrics"], agreement["overlap"][0]))
    shares = ", ".join(f"{m} {v:.2f}" for m, v in row.items())
    print(f"share of GRM's failures the others also find: {shares}")

    # 4. Open the worst scene's arrays: its worst replan, what was planned and predicted.
    with hs.Store(args.store) as store:
        scene = store[mined["scene"][0]]
    rows = np.flatnonzero(steps["scene"] == scene.scene)
    worst = rows[np.argmax(steps["grm"][rows])]
    replan = scene.replans[steps["replan"][worst]]
    best = int(steps["best"][worst])
    print(f"\n{scene!r}")
    columns = ", ".join(hs.STATE_COLUMNS)
    print(f"ego rows {scene.ego.rows.shape} ({columns}), observed {scene.ego.observed.sum()}")
    print(
        f"worst replan: {replan.index} at step {replan.step} (t = {replan.step * scene.dt_s:.1f} s), "
        f"GRM {steps['grm'][worst]:.3f}, RM {steps['rm'][worst]:.3f}"
    )
    print(
        f"  candidates {replan.candidates.shape}: executed {replan.executed}, best in hindsight {best}; "
        f"their end points {replan.candidates[replan.executed, -1, :2].round(2)} and "
        f"{replan.candidates[best, -1, :2].round(2)} m"
    )
    # ADE of each prediction against what the human then did, from the arrays
    # alone: the per-replan ADE is their mean (docs/method.md §4.3).
    horizon = np.arange(replan.step + 1, replan.step + 1 + replan.horizon)
    per_human = []
    for p in replan.predictions:
        human = scene.agents[p.agent]
        inside = horizon < human.num_rows
        observed = np.zeros((replan.horizon, 2))
        mask = np.zeros(replan.horizon, dtype=bool)
        observed[inside] = human.rows[horizon[inside], :2]
        mask[inside] = human.observed[horizon[inside]]
        value = hs.ade(p.modes, p.probs, observed, mask)
        if not np.isnan(value):
            per_human.append(value)
    modes = sorted({p.num_modes for p in replan.predictions})
    mean = f"{np.mean(per_human):.4f} m" if per_human else "none (no human observed)"
    print(
        f"  {len(replan.predictions)} humans predicted ({'/'.join(map(str, modes))} modes); "
        f"mean ADE {mean} (the steps table: {steps['ade'][worst]:.4f} m)"
    )

if __name__ == "__main__":
    main()
