#!/usr/bin/env python3
"""The paper's figures from one or more shoal runs (CSV exported by `shoal-log plot`).

Panels: trajectories in the tank (top view, first run), followers' positions in the leader's
frame (every run, steady window), distance to the leader against time (every run overlaid, as
the paper's trials), depth against time (every run).
"""
import argparse
import json
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load_run(d):
    truth = np.genfromtxt(os.path.join(d, "truth.csv"), delimiter=",", names=True)
    with open(os.path.join(d, "metrics.json")) as f:
        meta = json.load(f)
    return truth, meta


def robot_series(truth, rid):
    sel = truth["id"] == rid
    return {k: truth[k][sel] for k in truth.dtype.names}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--from", dest="from_s", type=float, default=None)
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    runs = [load_run(d) for d in a.runs]
    fig, ax = plt.subplots(2, 2, figsize=(12, 10))
    (top, rel), (dist, depth) = ax
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]

    truth0, meta0 = runs[0]
    ids = sorted(set(int(i) for i in truth0["id"]))
    follower_ids = {f["id"]: f for f in meta0["followers"]}
    for k, rid in enumerate(ids):
        s = robot_series(truth0, rid)
        label = follower_ids[rid]["name"] if rid in follower_ids else f"leader R{rid}"
        top.plot(s["y_m"], s["x_m"], color=colors[k % len(colors)], lw=1, label=label)
        top.plot(s["y_m"][:1], s["x_m"][:1], "o", color=colors[k % len(colors)], ms=4)
    top.set_xlabel("y (m)")
    top.set_ylabel("x (m)")
    top.set_aspect("equal", "datalim")
    top.set_title(f"{meta0['scenario']}: trajectories (top view, seed {meta0['seed']})")
    top.legend(fontsize=7, loc="best")

    for run_i, (truth, meta) in enumerate(runs):
        t0 = a.from_s if a.from_s is not None else meta["steady_from_s"]
        for k, f in enumerate(meta["followers"]):
            me = robot_series(truth, f["id"])
            ld = robot_series(truth, f["leader_id"] if f["leader_id"] >= 0 else 0)
            n = min(len(me["utime"]), len(ld["utime"]))
            t = me["utime"][:n] * 1e-6
            dx = me["x_m"][:n] - ld["x_m"][:n]
            dy = me["y_m"][:n] - ld["y_m"][:n]
            dz = me["z_m"][:n] - ld["z_m"][:n]
            c, s_ = np.cos(ld["yaw_rad"][:n]), np.sin(ld["yaw_rad"][:n])
            fwd, right = c * dx + s_ * dy, -s_ * dx + c * dy
            w = t >= t0
            col = colors[k % len(colors)]
            rel.plot(right[w], fwd[w], ".", ms=1, color=col, alpha=0.3)
            if run_i == 0:
                al = math.radians(f["slot_alpha_deg"])
                rel.plot(f["slot_lateral_m"] * math.sin(al), f["slot_lateral_m"] * math.cos(al),
                         "x", color=col, ms=10, mew=2, label=f"{f['name']} slot")
            dist.plot(t, np.sqrt(dx * dx + dy * dy + dz * dz), color=col, lw=0.7, alpha=0.6)
            depth.plot(t, me["z_m"][:n], color=col, lw=0.7, alpha=0.6)
        for rid in sorted(set(int(i) for i in truth["id"])):
            if rid not in [f["id"] for f in meta["followers"]]:
                s = robot_series(truth, rid)
                depth.plot(s["utime"] * 1e-6, s["z_m"], color="k", lw=1, alpha=0.6)
    rel.plot(0, 0, "k^", ms=10, label="leader (LED1), heading up")
    rel.set_xlabel("right of the leader (m)")
    rel.set_ylabel("ahead of the leader (m)")
    rel.set_aspect("equal", "datalim")
    rel.set_title(f"followers in the leader's frame, steady window ({len(runs)} run(s))")
    rel.legend(fontsize=7)
    dist.set_xlabel("time (s)")
    dist.set_ylabel("distance to the leader (m)")
    dist.set_title("distance to the leader, every run overlaid")
    depth.set_xlabel("time (s)")
    depth.set_ylabel("depth (m, down)")
    depth.invert_yaxis()
    depth.set_title("depth (black: leaders)")
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)


if __name__ == "__main__":
    main()
