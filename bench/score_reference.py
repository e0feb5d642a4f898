#!/usr/bin/python3
"""NumPy reference for `hindsight score`: the `tpp` reward of every candidate
of every replan of a store, written as a NumPy user would (float64, one
broadcast over candidates x steps x humans per replan, no skipping), and the
canonical regret it implies. It reads the store with Python's sqlite3 and
NumPy alone (docs/format.md, "The store"), so it is an independent check of
the scorer as well as a yardstick for its speed:

  bench/score_reference.py STORE [--steps steps.csv] [--scenes N]

prints the evaluations (candidate x human x step) per second of the whole
run (open, read, compute), and with --steps (a `hindsight score --steps`
table of the same store) the largest difference of r_exec, r_best and rm.
Run with Debian's /usr/bin/python3 and python3-numpy.
"""
import argparse
import csv
import math
import sqlite3
import sys
import time

import numpy as np

TPP_DEFAULTS = {"w_collision": 10.0, "w_lane": 1.0, "w_progress": 0.3, "w_control": 0.05,
                "collision_sharpness": 4.0}


def wrap(a):
    """Angles to (-pi, pi], as hindsight's WrapAngle."""
    a = np.fmod(a, 2 * math.pi)
    a = np.where(a > math.pi, a - 2 * math.pi, a)
    return np.where(a <= -math.pi, a + 2 * math.pi, a)


def sat_gap(ex, ey, ec, es, ehl, ehw, bx, by, bc, bs, bhl, bhw):
    """Signed separating-axis gap of two oriented boxes (docs/method.md)."""
    dx, dy = bx - ex, by - ey
    rc = np.abs(bc * ec + bs * es)
    rs = np.abs(bs * ec - bc * es)
    d1 = np.abs(dx * ec + dy * es) - ehl - (bhl * rc + bhw * rs)
    d2 = np.abs(-dx * es + dy * ec) - ehw - (bhl * rs + bhw * rc)
    d3 = np.abs(dx * bc + dy * bs) - bhl - (ehl * rc + ehw * rs)
    d4 = np.abs(-dx * bs + dy * bc) - bhw - (ehl * rs + ehw * rc)
    return np.maximum(np.maximum(d1, d2), np.maximum(d3, d4))


def collision_kernel(kappa, d):
    """sigma(-kappa d), without overflow."""
    z = kappa * d
    e = np.exp(-np.abs(z))
    return np.where(z >= 0, e / (1 + e), 1 / (1 + e))


def lane_segments(lanes):
    """Every lane's centreline segments, concatenated in lane order: start,
    direction, 1/|v|^2 (0 for a one-point lane), the lane's width."""
    parts = []
    for points, w in lanes:
        a = points[:-1] if len(points) > 1 else points
        v = points[1:] - points[:-1] if len(points) > 1 else np.zeros((1, 2))
        len2 = (v ** 2).sum(axis=1)
        inv = np.divide(1.0, len2, out=np.zeros_like(len2), where=len2 > 0)
        parts.append(np.column_stack([a, v, inv, np.full(len(a), w)]))
    return np.concatenate(parts) if parts else np.zeros((0, 6))


def lane_excess(px, py, segments, ego_width):
    """max(0, dist(p, nearest centreline) - (w - W)/2); ties to the first lane."""
    if len(segments) == 0:
        return np.zeros_like(px)
    ax, ay, vx, vy, inv, w = segments.T
    wx, wy = px[..., None] - ax, py[..., None] - ay
    t = np.clip((wx * vx + wy * vy) * inv, 0.0, 1.0)
    d2 = (wx - t * vx) ** 2 + (wy - t * vy) ** 2
    nearest = d2.argmin(axis=-1)  # the first segment of the smallest: the first lane on ties
    dist = np.sqrt(np.take_along_axis(d2, nearest[..., None], axis=-1)[..., 0])
    return np.maximum(0.0, dist - 0.5 * (w[nearest] - ego_width))


def score_store(path, max_scenes=None):
    db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    out = {}  # (scene id, replan index) -> (r_exec, r_best)
    evaluations = 0
    scenes = db.execute("SELECT scene, id, dt_s FROM scenes ORDER BY scene").fetchall()
    for scene, scene_id, dt in scenes[:max_scenes]:
        p = dict(TPP_DEFAULTS)
        p.update(db.execute("SELECT name, value FROM reward_params WHERE scene = ?", (scene,)))
        segments = lane_segments([(np.frombuffer(c, dtype="<f8").reshape(-1, 2), w) for w, c in
                                  db.execute("SELECT width_m, centerline FROM lanes WHERE "
                                             "scene = ? ORDER BY idx", (scene,))])
        agents = []
        for length, width, is_ego, n, rows, observed in db.execute(
                "SELECT length_m, width_m, is_ego, num_rows, rows, observed FROM agents "
                "WHERE scene = ? ORDER BY idx", (scene,)):
            agents.append((length, width, is_ego, np.frombuffer(rows, dtype="<f8").reshape(n, 4),
                           np.frombuffer(observed, dtype=np.uint8)))
        ego = next(a for a in agents if a[2])
        others = [a for a in agents if not a[2]]
        ehl, ehw = 0.5 * ego[0], 0.5 * ego[1]
        ohl = np.array([0.5 * a[0] for a in others])
        ohw = np.array([0.5 * a[1] for a in others])
        for idx, step, K, H, executed, blob in db.execute(
                "SELECT idx, step, num_candidates, horizon, executed, candidates FROM replans "
                "WHERE scene = ? ORDER BY idx", (scene,)):
            c = np.frombuffer(blob, dtype="<f8").reshape(K, H, 4)
            now = ego[3][step]
            # The humans' observed rows at step + 1 .. step + H: [H, M].
            M = len(others)
            ox, oy, oh = np.zeros((H, M)), np.zeros((H, M)), np.zeros((H, M))
            mask = np.zeros((H, M), dtype=bool)
            for j, a in enumerate(others):
                rows, obs = a[3], a[4]
                lo, hi = step + 1, min(step + 1 + H, len(rows))
                if hi > lo:
                    ox[: hi - lo, j], oy[: hi - lo, j], oh[: hi - lo, j] = rows[lo:hi, :3].T
                    mask[: hi - lo, j] = obs[lo:hi] != 0
            ex, ey, eh = c[..., 0, None], c[..., 1, None], c[..., 2, None]  # [K, H, 1]
            d = sat_gap(ex, ey, np.cos(eh), np.sin(eh), ehl, ehw, ox, oy, np.cos(oh), np.sin(oh),
                        ohl, ohw)  # [K, H, M]
            k = np.where(mask, collision_kernel(p["collision_sharpness"], d), 0.0)
            collision = k.sum(axis=(1, 2)) / H
            lane = lane_excess(c[..., 0], c[..., 1], segments, ego[1]).mean(axis=1) \
                if p["w_lane"] != 0 else 0.0
            d_sat = max(now[3], 2.0) * H * dt
            progress = (2 / math.pi) * np.arctan(np.hypot(c[:, -1, 0] - now[0],
                                                          c[:, -1, 1] - now[1]) / d_sat)
            speed = np.concatenate([np.full((K, 1), now[3]), c[:, :, 3]], axis=1)
            heading = np.concatenate([np.full((K, 1), now[2]), c[:, :, 2]], axis=1)
            accel = np.diff(speed, axis=1) / dt
            yaw_rate = wrap(np.diff(heading, axis=1)) / dt
            control = (accel ** 2 + yaw_rate ** 2).mean(axis=1)
            r = -(p["w_collision"] * collision + p["w_lane"] * lane + p["w_control"] * control) \
                + p["w_progress"] * progress
            out[(scene_id, idx)] = (r[executed], r.max())
            evaluations += K * H * M
    return out, evaluations


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("store")
    ap.add_argument("--steps", help="hindsight score --steps table (CSV) of the same store")
    ap.add_argument("--scenes", type=int, help="only the first N scenes (the rate is per "
                    "evaluation, so a few scenes measure it)")
    args = ap.parse_args()
    t0 = time.perf_counter()
    rewards, evaluations = score_store(args.store, args.scenes)
    seconds = time.perf_counter() - t0
    print(f"numpy reference: {len(rewards)} replans, {evaluations:.3g} evaluations in "
          f"{seconds:.2f} s: {evaluations / seconds:.3g} evaluations/s (1 thread, numpy "
          f"{np.__version__})")
    if args.steps:
        worst = {"r_exec": 0.0, "r_best": 0.0, "rm": 0.0}
        with open(args.steps) as f:
            rows = csv.DictReader(line for line in f if not line.startswith("#"))
            n = 0
            for row in rows:
                key = (row["scene"], int(row["replan"]))
                if key not in rewards and args.scenes is not None:
                    continue
                r_exec, r_best = rewards[key]
                for name, ref in (("r_exec", r_exec), ("r_best", r_best),
                                  ("rm", r_best - r_exec)):
                    worst[name] = max(worst[name], abs(float(row[name]) - ref)
                                      / max(1.0, abs(ref)))
                n += 1
        if n != len(rewards):
            sys.exit(f"score_reference: {args.steps} has {n} replans, the store {len(rewards)}")
        print("largest difference from hindsight, relative to max(1, |value|): " +
              ", ".join(f"{k} {v:.2g}" for k, v in worst.items()))


if __name__ == "__main__":
    main()
