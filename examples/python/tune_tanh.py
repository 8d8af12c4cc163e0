#!/usr/bin/env python3
"""Tune the tanh follower's parameters with CMA-ES on shoal/Follow-v0.

Each candidate is a set of `--set` overrides of the follower's `tanh:` and `steering:` blocks
(src/controller/shoal/controller/controller.h documents them); it is scored by running shoal's own
controller (shoal.gym.ShippedController) under those overrides on the training seeds. The tuned
parameters and the shipped defaults are then compared on held-out seeds.

Objective of one trial, in metres, over the validation's steady window (t >= 0.4 * duration,
shoal.validation.formation.default_windows; from 200 s of a 500 s trial):

    sd of the 3D LED1-to-LED1 distance to the leader
    + max(|mean of that distance - the slot's lateral_m| - slot_tol, 0)
                                  (a follower off its slot scores badly however steady it is;
                                  --slot-tol, default 0.02: the shipped follower's mean sits
                                  14.5 mm outside its 0.2 m slot, so the sd is what is tuned;
                                  0: every mm off counts)
    + 0.05 per contact episode with the leader (LED1s within 0.10 m, the whole trial)
    or 2.0 if the follower left the tank (the episode terminated)

A candidate's objective is the mean over the training seeds. CMA-ES (`cma`) searches the
parameters scaled to [0, 1] within the ranges below, starting from the shipped defaults.

    PYTHONPATH=build/python build/venv/bin/python3 examples/python/tune_tanh.py -j 2

The result is a function of the flags alone (not of -j): the same --seed gives the same JSON.
"""
import argparse
import json
import math
import multiprocessing
import os
import pathlib
import sys
import time

try:
    import cma
    import gymnasium
    import numpy as np

    import shoal.gym
    from shoal.gym.follow import SETUPS
    from shoal.validation import formation
except ImportError as e:
    sys.exit(f"tune_tanh: {e}: run it with build/venv/bin/python3 and PYTHONPATH=build/python")

# The parameters tuned: key under the follower's `controller:` block, the shipped default (the
# C++ default, controller.h; the 5.1 scenarios set none of them) and the range searched, within
# what params.cc accepts.
PARAMS = (
    # Caudal at large distances; the robot's maximum is the ceiling.
    {"key": "tanh.caudal_max_hz", "default": 3.0, "low": 0.5, "high": 3.0},
    # Distance over which the caudal saturates: small = bang-bang, large = slow approach.
    {"key": "tanh.scale_m", "default": 0.6, "low": 0.05, "high": 2.0},
    # Yaw-rate damping of the steering (0 = the paper's rule).
    {"key": "steering.damping_s", "default": 1.0, "low": 0.0, "high": 5.0},
    # Pectoral on the far side at a small bearing (the shipped maximum is 10 Hz).
    {"key": "steering.pectoral_min_hz", "default": 5.0, "low": 0.0, "high": 10.0},
)

TANH_SETUPS = ("5.1_outside", "5.1_inside")  # Follow-v0's set-ups whose follower runs tanh
CONTACT_PENALTY_M = 0.05
FAIL_PENALTY_M = 2.0
SIGMA0 = 0.3  # initial step, in the [0, 1] scaled parameters


def source_dir():
    """The source tree (scenarios): $SHOAL_SOURCE_DIR, else the one this file is in."""
    env = os.environ.get("SHOAL_SOURCE_DIR")
    return pathlib.Path(env) if env else pathlib.Path(__file__).resolve().parents[2]


def scenario_of(setup):
    """(scenario path, follower id) of a Follow-v0 set-up."""
    name, follower = SETUPS[setup]
    path = source_dir() / "config" / "scenarios" / f"{name}.yaml"
    if not path.is_file():
        raise SystemExit(f"tune_tanh: {path}: no such scenario (set SHOAL_SOURCE_DIR to the "
                         "source tree)")
    return str(path), follower


def to_values(x):
    """Parameter values from a point of [0, 1]^n."""
    return [p["low"] + min(max(float(u), 0.0), 1.0) * (p["high"] - p["low"])
            for p, u in zip(PARAMS, x)]


def to_unit(values):
    return [(v - p["low"]) / (p["high"] - p["low"]) for p, v in zip(PARAMS, values)]


def overrides(prefix, values):
    """--set paths; repr() keeps every double exact."""
    return [f"{prefix}{p['key']}={v!r}" for p, v in zip(PARAMS, values)]


def episode(task):
    """One trial of the shipped controller under overrides: the validation's metrics and the
    objective. task: (scenario, follower, perception, duration_s, slot_tol_m, sets, seed)."""
    scenario, follower, perception, duration_s, slot_tol_m, sets, seed = task
    env = gymnasium.make("shoal/Follow-v0", scenario=scenario, follower=follower,
                         perception=perception, set=list(sets), duration_s=duration_s)
    u = env.unwrapped
    policy = shoal.gym.ShippedController(env)
    obs, info = env.reset(seed=seed)
    policy.reset()
    ids = [r["id"] for r in u.sim.robots]
    t, xyz, yaw = [], {i: [] for i in ids}, {i: [] for i in ids}

    def record(time_s):
        t.append(time_s)
        for row in u.sim.truth():
            xyz[int(row["id"])].append(row["position_m"].copy())
            yaw[int(row["id"])].append(float(row["yaw_rad"]))

    record(info["time_s"])
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(policy(obs))
        record(info["time_s"])
    env.close()

    slot = next(r for r in u.sim.robots if r["id"] == follower)
    lateral = slot["slot_lateral_m"]
    steady_from_s, converge_by_s = formation.default_windows(duration_s)
    if terminated or t[-1] < steady_from_s:
        return {"seed": seed, "left_tank": True, "dist_sd_m": None, "dist_mean_m": None,
                "slot_mean_m": None, "converged": False, "contacts": 0,
                "objective_m": FAIL_PENALTY_M}
    traj = formation.Trajectories(t, {i: np.array(v) for i, v in xyz.items()},
                                  {i: np.array(v) for i, v in yaw.items()})
    m = formation.follower_metrics(traj, follower, u.leader, slot["slot_alpha_rad"], lateral,
                                   steady_from_s, converge_by_s)
    contacts = sum(1 for e in formation.contact_episodes(traj) if u.leader in (e["a"], e["b"]))
    off_slot = max(abs(m["dist_leader_mean_m"] - lateral) - slot_tol_m, 0.0)
    objective = m["dist_leader_sd_m"] + off_slot + CONTACT_PENALTY_M * contacts
    return {"seed": seed, "left_tank": False, "dist_sd_m": m["dist_leader_sd_m"],
            "dist_mean_m": m["dist_leader_mean_m"], "slot_mean_m": m["dist_slot_mean_m"],
            "converged": m["converged"], "contacts": contacts, "objective_m": objective}


class Evaluator:
    """Runs candidates on seeds, in this process or a pool; results in the order asked."""

    def __init__(self, args, scenario, follower, prefix):
        self.base = (scenario, follower, args.perception, args.duration, args.slot_tol)
        self.prefix = prefix
        self.pool = multiprocessing.Pool(args.jobs) if args.jobs > 1 else None
        self.episodes = 0

    def trials(self, candidates, seeds):
        """Per candidate (a list of values, or None for the shipped defaults), its trials."""
        tasks = [self.base + (tuple(overrides(self.prefix, c)) if c is not None else (), s)
                 for c in candidates for s in seeds]
        out = self.pool.map(episode, tasks) if self.pool else [episode(x) for x in tasks]
        self.episodes += len(tasks)
        n = len(seeds)
        return [out[i * n:(i + 1) * n] for i in range(len(candidates))]

    def close(self):
        if self.pool:
            self.pool.close()
            self.pool.join()


def objective(trials):
    return sum(r["objective_m"] for r in trials) / len(trials)


def summary(trials):
    ok = [r for r in trials if not r["left_tank"]]

    def mean(k):
        return sum(r[k] for r in ok) / len(ok) if ok else None  # JSON has no NaN

    return {"trials": len(trials), "dist_sd_m": mean("dist_sd_m"),
            "dist_mean_m": mean("dist_mean_m"), "slot_mean_m": mean("slot_mean_m"),
            "converged": sum(r["converged"] for r in trials),
            "contacts": sum(r["contacts"] for r in trials),
            "left_tank": sum(r["left_tank"] for r in trials),
            "objective_m": objective(trials)}


def tune(args, ev):
    """CMA-ES within the budget: (best values, their training objective, history)."""
    x0 = to_unit([p["default"] for p in PARAMS])
    popsize = min(4 + int(3 * math.log(len(PARAMS))), args.budget)  # cma's default, or less
    es = cma.CMAEvolutionStrategy(x0, SIGMA0, {
        "bounds": [0.0, 1.0], "seed": args.seed, "popsize": popsize,
        "verbose": -9, "verb_disp": 0, "verb_log": 0})
    best, best_f, history, evals = None, math.inf, [], 0
    while evals + popsize <= args.budget and not es.stop():
        xs = es.ask()
        candidates = [to_values(x) for x in xs]
        fs = [objective(t) for t in ev.trials(candidates, args.train_seeds)]
        es.tell(xs, fs)
        evals += len(xs)
        for c, f in zip(candidates, fs):
            if f < best_f:  # strict: the first of equal candidates
                best, best_f = c, f
        history.append({"evaluations": evals, "best_m": best_f, "generation_best_m": min(fs)})
        print(f"tune_tanh: {evals}/{args.budget} evaluations, best objective "
              f"{best_f * 1e3:.3f} mm", file=sys.stderr, flush=True)
    return best, best_f, history


def seed_list(text):
    """'0-29', '3,5,7-9': a list of distinct non-negative ints, in the order given."""
    seeds = []
    for part in text.split(","):
        a, sep, b = part.strip().partition("-")
        try:
            lo = int(a)
            hi = int(b) if sep else lo
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: seeds are N, N-M or a comma list")
        if lo < 0 or hi < lo:
            raise argparse.ArgumentTypeError(f"{text!r}: {part.strip()!r} is not a range "
                                             "of non-negative seeds")
        seeds += [s for s in range(lo, hi + 1) if s not in seeds]
    return seeds


def bounded_int(lo):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer")
        if v < lo:
            raise argparse.ArgumentTypeError(f"{v} is below {lo}")
        return v
    return parse


def positive_float(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number")
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a positive number of seconds")
    return v


def non_negative_float(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number")
    if not (v >= 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"{text!r} must be a non-negative distance")
    return v


def parse_args(argv):
    p = argparse.ArgumentParser(
        description="Tune the tanh follower's parameters with CMA-ES on shoal/Follow-v0 and "
                    "compare them with the shipped defaults on held-out seeds.")
    p.add_argument("--setup", choices=TANH_SETUPS, default="5.1_outside",
                   help="Follow-v0 set-up (default %(default)s)")
    p.add_argument("--perception", choices=("analytic", "rendered"), default="analytic",
                   help="default %(default)s")
    p.add_argument("--train-seeds", type=seed_list, default=seed_list("1000-1009"),
                   help="trials scored during the search (default 1000-1009)")
    p.add_argument("--test-seeds", type=seed_list, default=seed_list("0-29"),
                   help="held-out trials, disjoint from the training ones (default 0-29, the "
                        "validation's trials)")
    p.add_argument("--budget", type=bounded_int(2), default=200,
                   help="candidate evaluations, each on every training seed (default "
                        "%(default)s)")
    p.add_argument("--seed", type=bounded_int(1), default=1,
                   help="CMA-ES's seed, >= 1 (cma takes 0 as 'from the clock'; default "
                        "%(default)s)")
    p.add_argument("--duration", type=positive_float, default=500.0,
                   help="trial length, s (default %(default)s, the scenario's)")
    p.add_argument("--slot-tol", type=non_negative_float, default=0.02, metavar="M",
                   help="mean distance to the leader this close to the slot's lateral_m costs "
                        "nothing, m (default %(default)s)")
    p.add_argument("-j", "--jobs", type=bounded_int(1), default=1,
                   help="parallel trials (default %(default)s)")
    p.add_argument("--out", type=pathlib.Path, help="write the result as JSON here")
    args = p.parse_args(argv)
    both = sorted(set(args.train_seeds) & set(args.test_seeds))
    if both:
        p.error(f"--train-seeds and --test-seeds share {', '.join(map(str, both[:5]))}"
                f"{' ...' if len(both) > 5 else ''}: held-out seeds must be disjoint")
    if args.out is not None and not args.out.parent.is_dir():
        p.error(f"--out {args.out}: no directory {args.out.parent}")
    return args


def seeds_text(seeds):
    """[0, 1, 2, 5] -> '0-2,5'."""
    runs, start = [], None
    for i, s in enumerate(seeds):
        if start is None:
            start = s
        if i + 1 == len(seeds) or seeds[i + 1] != s + 1:
            runs.append(f"{start}-{s}" if s != start else f"{s}")
            start = None
    return ",".join(runs)


def table(result):
    """The printed comparison: parameters, then the held-out trials."""
    rows = [f"{'parameter':<28}{'default':>10}{'tuned':>10}"]
    for p in result["parameters"]:
        rows.append(f"{p['key']:<28}{p['default']:>10.4g}{p['tuned']:>10.4g}")
    d, t = result["test"]["default"], result["test"]["tuned"]
    n = d["trials"]
    rows += ["", f"held-out seeds {seeds_text(result['test_seeds'])} ({n} trials, "
             f"{result['setup']}, {result['perception']}, {result['duration_s']:g} s, "
             f"steady from {result['steady_from_s']:g} s)",
             f"{'':<28}{'default':>10}{'tuned':>10}"]

    def mm(k):
        return "".join(f"{'-':>10}" if v[k] is None else f"{v[k] * 1e3:>10.2f}" for v in (d, t))

    rows += [f"{'distance sd (mm)':<28}{mm('dist_sd_m')}",
             f"{'distance mean (mm)':<28}{mm('dist_mean_m')}",
             f"{'slot distance mean (mm)':<28}{mm('slot_mean_m')}",
             f"{'converged':<28}{str(d['converged']) + '/' + str(n):>10}"
             f"{str(t['converged']) + '/' + str(n):>10}",
             f"{'contacts':<28}{d['contacts']:>10}{t['contacts']:>10}",
             f"{'left the tank':<28}{d['left_tank']:>10}{t['left_tank']:>10}",
             f"{'objective (mm)':<28}{mm('objective_m')}"]
    return "\n".join(rows)


def main(argv=None):
    start = time.monotonic()
    args = parse_args(argv)
    scenario, follower = scenario_of(args.setup)
    probe = gymnasium.make("shoal/Follow-v0", scenario=scenario, follower=follower,
                           perception=args.perception)
    followers = [r["id"] for r in probe.unwrapped.sim.robots if r["role"] == "follower"]
    prefix = f"followers.{followers.index(follower)}.controller."
    probe.close()

    ev = Evaluator(args, scenario, follower, prefix)
    try:
        best, best_f, history = tune(args, ev)
        default_train = objective(ev.trials([None], args.train_seeds)[0])
        default_test, tuned_test = ev.trials([None, best], args.test_seeds)
    finally:
        ev.close()

    steady_from_s, converge_by_s = formation.default_windows(args.duration)
    result = {
        "setup": args.setup, "scenario": pathlib.Path(scenario).name, "follower": follower,
        "perception": args.perception, "duration_s": args.duration, "slot_tol_m": args.slot_tol,
        "steady_from_s": steady_from_s, "converge_by_s": converge_by_s,
        "train_seeds": args.train_seeds, "test_seeds": args.test_seeds,
        "budget": args.budget, "seed": args.seed, "evaluations": history[-1]["evaluations"],
        "parameters": [dict(p, tuned=v) for p, v in zip(PARAMS, best)],
        "overrides": overrides(prefix, best),
        "train": {"default_objective_m": default_train, "tuned_objective_m": best_f},
        "history": history,
        "test": {"default": summary(default_test), "tuned": summary(tuned_test),
                 "default_trials": default_test, "tuned_trials": tuned_test},
    }
    print(table(result))
    print("\ntuned overrides (shoal-sim --set):\n  " + "\n  ".join(result["overrides"]))
    if args.out is not None:
        args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"\ntune_tanh: {time.monotonic() - start:.1f} s ({ev.episodes} trials, -j {args.jobs})")


if __name__ == "__main__":
    main()
