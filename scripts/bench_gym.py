#!/usr/bin/python3
"""Benchmarks of the Gymnasium environments (issue 35), for docs/BENCHMARKS.md
(scripts/bench_e2e.py renders them): shoal/Follow-v0's environment steps per second on one core,
analytic and rendered (with and without the camera images in the observation), with the shipped
controller as the policy and with uniformly random actions; gymnasium.vector's SyncVectorEnv and
AsyncVectorEnv of 2 and 4 environments; the same loop in C++ (shoal-sim --in-process on the same
scenario and seed), hence Python's cost per step; and the authors' simulator's cost per step on
the same set-up, if its copy is at /work/shared/reference. Writes bench-results/gym.json.

  /usr/bin/python3 scripts/bench_gym.py [--build build] [--out bench-results/gym.json]
                                        [--reps 5] [--quick]

This driver is standard library only. Each measurement runs in a process of its own under
`taskset` (core 0; the 2-core AsyncVectorEnv rows cores 0 and 1), the build's venv Python with
the build's package on PYTHONPATH (a snapshot of BUILD/python: the build dir is shared);
repetitions are interleaved (each goes once through every measurement) and every figure is the
median over them.
"""
import argparse
import datetime
import functools
import json
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV_ID = "shoal/Follow-v0"
SETUP = "5.1_outside"  # FollowEnv's default
SCENARIO = os.path.join(ROOT, "config", "scenarios", "5_1_outside_tanh.yaml")
FOLLOWER = 1
SEED = 1  # the scenario's own seed: shoal-sim's default, so the C++ run is the same trial
REFERENCE = "/work/shared/reference/fastsim"
REFERENCE_EXPERIMENT = "exp3"  # the authors' 5.1, outside, tanh: 1 leader and 1 follower
REFERENCE_SHORT_S = 50  # the short run whose wall time is taken off the full run's (start-up)
VECTOR_SIZES = (2, 4)
# Near the wall or the floor the physics runs Bullet's full step instead of its free-flight fast
# path (src/sim/world.cc: a hull within 0.02 m of either): the steps that end with the follower's
# hull this near the wall or floor are counted apart (the episode ends at 0.05 m; a step's 0.5 s
# can take a robot from there into the wall).
NEAR_M = 0.10


def log(msg):
    print(f"bench_gym: {msg}", flush=True)


def rel(path):
    return os.path.relpath(path, ROOT) if path.startswith(ROOT + os.sep) else path


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


# ---------------------------------------------------------------------------------------------
# Measurements, each in its own pinned process (--measure): the venv's Python, gymnasium


def cpu_of(pid):
    """User + system CPU s of a process so far, from /proc (None once it has gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            st = f.read()
    except OSError:
        return None
    fields = st[st.rindex(")") + 2:].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def clearance_m(env):
    """The follower's hull's distance to the tank's wall or floor, whichever is nearer, as the
    environment measures it for its termination (shoal.gym.common.Judge)."""
    u = env.unwrapped
    return min(u._scoring.judge.clearance(u.sim.truth(), u.follower))


def timed_reset(env, seed):
    t0 = time.perf_counter()
    out = env.reset(seed=seed)
    return out, time.perf_counter() - t0


def measure_single(cfg):
    """One environment: the shipped controller over one episode (its final state hash, to set
    beside shoal-sim's), or random actions over episodes until cfg['steps'] steps. Time in
    env.step only (the policy's apart, resets apart)."""
    import gymnasium
    import shoal.gym

    kw = {"perception": cfg["perception"]}
    if cfg["images"]:
        kw["images"] = True
    t0 = time.perf_counter()
    env = gymnasium.make(ENV_ID, **kw)
    make_s = time.perf_counter() - t0
    res = {"make_s": make_s, "steps": 0, "episodes": 0, "step_s": 0.0, "policy_s": 0.0,
           "resets_s": []}
    perf = time.perf_counter
    if cfg["policy"] == "shipped":
        policy = shoal.gym.ShippedController(env)
        (obs, _), dt = timed_reset(env, SEED)
        res["first_reset_s"] = dt
        policy.reset()
        n, t_step, t_pol = 0, 0.0, 0.0
        c0 = time.process_time()  # all the process's threads (the renderer's too)
        while n < cfg["steps"]:
            t0 = perf()
            a = policy(obs)
            t1 = perf()
            obs, _, term, trunc, info = env.step(a)
            t2 = perf()
            t_pol += t1 - t0
            t_step += t2 - t1
            n += 1
            if term or trunc:
                break
        res["loop_cpu_s"] = time.process_time() - c0
        res.update(steps=n, episodes=1, step_s=t_step, policy_s=t_pol, ended=term or trunc,
                   sim_time_s=info["time_s"], slot_distance_m=info["slot_distance_m"])
        if trunc:  # the whole episode: the final state, as shoal-sim --in-process reports it
            res["final_hash"] = "%016x" % env.unwrapped.sim.state_hash()
        for k in range(5):  # what a reset costs once the environment has run
            res["resets_s"].append(timed_reset(env, SEED + 1 + k)[1])
    else:
        env.action_space.seed(cfg["rep"])
        # Drawn beforehand: what drawing costs is the user's (measured apart below).
        actions = [env.action_space.sample() for _ in range(cfg["steps"])]
        n, t_step, first = 0, 0.0, True
        near_n, near_s = 0, 0.0
        while n < cfg["steps"]:
            _, dt = timed_reset(env, 1000 * (cfg["rep"] + 1) + res["episodes"])
            if first:
                res["first_reset_s"], first = dt, False
            else:
                res["resets_s"].append(dt)
            res["episodes"] += 1
            while n < cfg["steps"]:
                a = actions[n]
                t0 = perf()
                _, _, term, trunc, _ = env.step(a)
                dt = perf() - t0
                t_step += dt
                n += 1
                if clearance_m(env) < NEAR_M:  # (after the clock: not in the figures)
                    near_n, near_s = near_n + 1, near_s + dt
                if term or trunc:
                    break
        res.update(steps=n, step_s=t_step, near_steps=near_n, near_s=near_s)
        k = 2000
        t0 = perf()
        for _ in range(k):
            env.action_space.sample()
        res["sample_s"] = (perf() - t0) / k
    env.close()
    return res


def make_shipped_env(perception):
    """Follow-v0 whose step ignores the action it is given and takes the shipped controller's:
    the vector's machinery runs as with any policy, and every episode is the realistic one of
    the single environment's shipped rows (the controller runs in the environment's process,
    its small cost included)."""
    import gymnasium
    import shoal.gym

    class ShippedActions(gymnasium.Wrapper):
        def __init__(self, env):
            super().__init__(env)
            self.policy = shoal.gym.ShippedController(env)

        def reset(self, **kw):
            out = self.env.reset(**kw)
            self.policy.reset()
            return out

        def step(self, action):
            return self.env.step(self.policy())

    return ShippedActions(gymnasium.make(ENV_ID, perception=perception))


def make_random_env(perception):
    import gymnasium
    import shoal.gym  # noqa: F401 (registers the environment in the worker)
    return gymnasium.make(ENV_ID, perception=perception)


def measure_vector(cfg):
    """A SyncVectorEnv or AsyncVectorEnv of cfg['n'] analytic environments for cfg['steps']
    vector steps; sub-environments that end are reset by the vector (its default autoreset:
    at their next step, which counts as a step), so the random rows hold resets."""
    import gymnasium
    import numpy as np

    make = make_shipped_env if cfg["policy"] == "shipped" else make_random_env
    fns = [functools.partial(make, "analytic") for _ in range(cfg["n"])]
    vec_cls = gymnasium.vector.SyncVectorEnv if cfg["kind"] == "sync" else \
        gymnasium.vector.AsyncVectorEnv
    vec = vec_cls(fns)
    try:
        vec.reset(seed=1000 * (cfg["rep"] + 1))
        vec.action_space.seed(cfg["rep"])
        if cfg["policy"] == "shipped":
            actions = [np.zeros(vec.action_space.shape, vec.action_space.dtype)] * cfg["steps"]
        else:
            actions = [vec.action_space.sample() for _ in range(cfg["steps"])]
        pids = [os.getpid()] + [p.pid for p in getattr(vec, "processes", [])]
        cpu0 = [cpu_of(p) for p in pids]
        ends = 0
        t0 = time.perf_counter()
        for a in actions:
            _, _, term, trunc, _ = vec.step(a)
            ends += int(np.count_nonzero(term | trunc))
        wall = time.perf_counter() - t0
        cpu1 = [cpu_of(p) for p in pids]
        cpu = sum(b - a for a, b in zip(cpu0, cpu1) if a is not None and b is not None)
    finally:
        vec.close()
    return {"steps": cfg["steps"] * cfg["n"], "vector_steps": cfg["steps"], "wall_s": wall,
            "cpu_s": cpu, "processes": len(pids), "episodes_ended": ends}


def measure_main(spec):
    cfg = json.loads(spec)
    fn = measure_single if cfg["part"] == "single" else measure_vector
    res = fn(cfg)
    res["affinity"] = sorted(os.sched_getaffinity(0))
    print("RESULT " + json.dumps(res), flush=True)
    return 0


# ---------------------------------------------------------------------------------------------
# The driver


def run_measure(cfg, py, pythonpath, cpus, timeout=600):
    """cfg measured in a process of its own pinned to `cpus`; its result, or {error}."""
    env = dict(os.environ, PYTHONPATH=pythonpath, SHOAL_SOURCE_DIR=ROOT)
    cmd = ["taskset", "-c", cpus, py, os.path.abspath(__file__), "--measure", json.dumps(cfg)]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"error": f"timed out after {timeout} s"}
    for line in p.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    err = (p.stderr.strip().splitlines() or ["?"])[-1]
    return {"error": f"exit {p.returncode}: {err}"}


def run_cpp(sim, perception, tmp):
    """shoal-sim --in-process on the same scenario and seed, pinned to core 0: the follower's
    cycles (its controller's) and the loop's wall time from the run report."""
    report = os.path.join(tmp, "cpp.report")
    cmd = ["taskset", "-c", "0", sim, "--scenario", SCENARIO, "--in-process", "--perception",
           perception, "--seed", str(SEED), "--quiet", "--report", report]
    p = subprocess.run(cmd, capture_output=True, text=True)
    try:
        with open(report) as f:
            rep = json.load(f)
    except (OSError, ValueError):
        rep = {"error": (p.stderr.strip().splitlines() or ["no report"])[-1]}
    if p.returncode != 0 or rep.get("error") or rep.get("interrupted"):
        return {"error": f"shoal-sim exit {p.returncode}: {rep.get('error') or 'interrupted'}"}
    cycles = rep["cycles"].get(f"controller R{FOLLOWER}")
    if not cycles:
        return {"error": f"no controller R{FOLLOWER} cycles in the run report"}
    return {"cycles": cycles, "loop_wall_s": rep["loop_wall_s"], "loop_cpu_s": rep["loop_cpu_s"],
            "sim_time_s": rep["sim_time_s"], "ticks": rep["ticks"],
            "stage_s": rep["stage_s"], "final_hash": rep["final_hash"]}


def reference_copy(tmp):
    """A patched copy of the authors' simulator in `tmp` (it writes its logs beside itself):
    trial SEED only, the simulated time from its command line, no calls to the plotting
    scripts the reference copy does not include. Returns (heap dir, robots, clock Hz) or raises
    with the reason it cannot run."""
    src = os.path.join(REFERENCE, "heap")
    if not os.path.isfile(os.path.join(src, "simulation.py")):
        raise RuntimeError(f"no copy of the authors' simulator at {REFERENCE}")
    for mod in ("numpy", "scipy"):
        p = subprocess.run(["/usr/bin/python3", "-c", f"import {mod}"], capture_output=True)
        if p.returncode != 0:
            raise RuntimeError(f"/usr/bin/python3 has no {mod} (Debian: python3-{mod})")
    copy = os.path.join(tmp, "fastsim")
    shutil.copytree(REFERENCE, copy, ignore=shutil.ignore_patterns("logfiles", ".git"))
    heap = os.path.join(copy, "heap")
    path = os.path.join(heap, "simulation.py")
    text = open(path).read()
    patches = (("for i_trial in range(no_trial):", f"for i_trial in range({SEED}, {SEED + 1}):"),
               ("simulation_time = 500", "simulation_time = int(sys.argv[2])"),
               ("os.system(", "(lambda *_: 0)("))
    for old, new in patches:
        if old not in text:
            raise RuntimeError(f"{rel(path)}: `{old}` not found (another version?)")
        text = text.replace(old, new)
    open(path, "w").write(text)
    m = re.search(r"^clock_freq\s*=\s*(\d+)", text, re.M)
    exp = open(os.path.join(heap, "fishfood", REFERENCE_EXPERIMENT + ".py")).read()
    n = re.search(r"^N_fish\s*=\s*(\d+)", exp, re.M)
    if not m or not n:
        raise RuntimeError("cannot read clock_freq or N_fish from the reference copy")
    os.makedirs(os.path.join(heap, "logfiles"), exist_ok=True)
    return heap, int(n.group(1)), int(m.group(1))


def run_reference(heap, duration_s):
    """(wall s, CPU s) of one trial of the reference experiment simulating duration_s, pinned to
    core 0 (the whole process: interpreter, imports and its log file included)."""
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    p = subprocess.run(["taskset", "-c", "0", "/usr/bin/python3", "simulation.py",
                        REFERENCE_EXPERIMENT, str(duration_s)], cwd=heap, capture_output=True,
                       text=True)
    wall = time.monotonic() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = ru1.ru_utime + ru1.ru_stime - ru0.ru_utime - ru0.ru_stime
    if p.returncode != 0:
        raise RuntimeError("simulation.py exit %d: %s" % (
            p.returncode, (p.stderr.strip().splitlines() or ["?"])[-1]))
    for f in os.listdir(os.path.join(heap, "logfiles")):
        os.remove(os.path.join(heap, "logfiles", f))
    return wall, cpu


def sources_match(build):
    """The files of src/python/shoal/gym/ that BUILD/python/shoal/gym/ lacks or holds otherwise
    (the build copies them there)."""
    src = os.path.join(ROOT, "src", "python", "shoal", "gym")
    dst = os.path.join(build, "python", "shoal", "gym")
    differ = []
    for fn in sorted(os.listdir(src)):
        if not fn.endswith(".py"):
            continue
        try:
            with open(os.path.join(src, fn), "rb") as a, open(os.path.join(dst, fn), "rb") as b:
                same = a.read() == b.read()
        except OSError:
            same = False
        if not same:
            differ.append(fn)
    return differ


def snapshot(build, tmp):
    """Copies of BUILD/bin/shoal-sim and BUILD/python: the build dir is shared, and a rebuild
    in the middle of the runs would mix two versions."""
    d = os.path.join(tmp, "build")
    os.makedirs(os.path.join(d, "bin"))
    for _ in range(60):
        try:
            shutil.copy2(os.path.join(build, "bin", "shoal-sim"), os.path.join(d, "bin"))
            shutil.copytree(os.path.join(build, "python"), os.path.join(d, "python"),
                            ignore=shutil.ignore_patterns("__pycache__"), dirs_exist_ok=True)
            return d
        except OSError:
            time.sleep(5)
    sys.exit(f"bench_gym: cannot copy {build}/bin/shoal-sim and {build}/python (make build)")


def summarise(runs):
    """Medians over the repetitions of each measurement, and the figures derived from them."""
    out = {}
    for key, rs in runs.items():
        ok = [r for r in rs if "error" not in r]
        e = {"reps": len(ok)}
        if not ok:
            e["error"] = rs[0]["error"] if rs else "not run"
            out[key] = e
            continue
        if key.startswith("single/"):
            e["steps"] = ok[0]["steps"]
            e["episodes"] = median([r["episodes"] for r in ok])
            e["step_us"] = median([1e6 * r["step_s"] / r["steps"] for r in ok])
            e["all_step_us"] = [1e6 * r["step_s"] / r["steps"] for r in ok]
            e["steps_per_s"] = 1e6 / e["step_us"]
            if key.endswith("/shipped"):
                e["loop_us"] = median([1e6 * (r["step_s"] + r["policy_s"]) / r["steps"]
                                       for r in ok])
                e["policy_us"] = median([1e6 * r["policy_s"] / r["steps"] for r in ok])
                e["loop_steps_per_s"] = 1e6 / e["loop_us"]
                e["loop_cpu_us"] = median([1e6 * r["loop_cpu_s"] / r["steps"] for r in ok])
                e["sim_time_s"] = ok[0]["sim_time_s"]
                e["slot_distance_m"] = ok[0]["slot_distance_m"]
                e["final_hash"] = ok[0].get("final_hash")
                e["hash_repeats"] = len({r.get("final_hash") for r in ok}) == 1
            else:
                e["sample_us"] = median([1e6 * r["sample_s"] for r in ok])
                e["near_m"] = NEAR_M
                e["near_share"] = median([r["near_steps"] / r["steps"] for r in ok])
                e["near_time_share"] = median([r["near_s"] / r["step_s"] for r in ok])
                e["near_step_us"] = median([1e6 * r["near_s"] / r["near_steps"] for r in ok
                                            if r["near_steps"]])
                e["away_step_us"] = median([1e6 * (r["step_s"] - r["near_s"]) /
                                            (r["steps"] - r["near_steps"]) for r in ok
                                            if r["steps"] > r["near_steps"]])
            resets = [x for r in ok for x in r["resets_s"]]
            e["reset_ms"] = 1e3 * median(resets) if resets else None
            e["first_reset_ms"] = 1e3 * median([r["first_reset_s"] for r in ok])
            e["make_ms"] = 1e3 * median([r["make_s"] for r in ok])
            e["cores"] = ok[0]["affinity"]
        elif key.startswith("vector/"):
            e["steps"] = ok[0]["steps"]
            e["steps_per_s"] = median([r["steps"] / r["wall_s"] for r in ok])
            e["all_steps_per_s"] = [r["steps"] / r["wall_s"] for r in ok]
            e["cores_busy"] = median([r["cpu_s"] / r["wall_s"] for r in ok])
            e["processes"] = ok[0]["processes"]
            e["episodes_ended_per_1000"] = median([1e3 * r["episodes_ended"] / r["steps"]
                                                   for r in ok])
            e["cores"] = ok[0]["affinity"]
        elif key.startswith("cpp/"):
            e["cycles"] = ok[0]["cycles"]
            e["cycle_us"] = median([1e6 * r["loop_wall_s"] / r["cycles"] for r in ok])
            e["all_cycle_us"] = [1e6 * r["loop_wall_s"] / r["cycles"] for r in ok]
            e["cycles_per_s"] = 1e6 / e["cycle_us"]
            e["cycle_cpu_us"] = median([1e6 * r["loop_cpu_s"] / r["cycles"] for r in ok])
            e["sim_time_s"] = ok[0]["sim_time_s"]
            e["ticks"] = ok[0]["ticks"]
            e["final_hash"] = ok[0]["final_hash"]
            e["stage_us"] = {s: median([1e6 * r["stage_s"].get(s, 0.0) / r["cycles"] for r in ok])
                             for s in ok[0]["stage_s"]}
        out[key] = e
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench-results", "gym.json"))
    ap.add_argument("--reps", type=int, default=None,
                    help="repetitions (default 5; 3 with --quick)")
    ap.add_argument("--quick", action="store_true",
                    help="3 repetitions, 300 random-action steps and 300 vector steps (the "
                         "shipped controller's rows still run a whole episode)")
    ap.add_argument("--measure", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.measure:
        return measure_main(a.measure)
    reps = a.reps or (3 if a.quick else 5)
    steps = 300 if a.quick else 1000  # random-action steps; vector steps
    build = os.path.abspath(a.build)
    py = os.path.join(build, "venv", "bin", "python3")
    for f in (py, os.path.join(build, "bin", "shoal-sim")):
        if not os.access(f, os.X_OK):
            sys.exit(f"bench_gym: {f} missing: build first (make build)")
    if not [f for f in os.listdir(os.path.join(build, "python", "shoal"))
            if f.startswith("sim.") and f.endswith(".so")]:
        sys.exit(f"bench_gym: no {build}/python/shoal/sim*.so: build first (make build)")
    cores = sorted(os.sched_getaffinity(0))
    t_start = time.monotonic()
    res = {"command": f"/usr/bin/python3 scripts/bench_gym.py --build {rel(build)} --out "
                      f"{rel(os.path.abspath(a.out))}" + (" --quick" if a.quick else "") +
                      (f" --reps {a.reps}" if a.reps else ""),
           "date": datetime.datetime.now().astimezone().strftime("%Y-%m-%d %H:%M %Z"),
           "load_start": os.getloadavg(), "reps": reps, "quick": a.quick,
           "env_id": ENV_ID, "setup": SETUP, "scenario": rel(SCENARIO), "seed": SEED,
           "follower": FOLLOWER, "random_steps": steps, "vector_steps": steps,
           "cores_available": len(cores), "build_differs": sources_match(build)}
    tmp = tempfile.mkdtemp(prefix="shoal-bench-gym-")
    try:
        snap = snapshot(build, tmp)
        pythonpath = os.path.join(snap, "python")
        p = subprocess.run([py, "-c", "import gymnasium, sys; print(gymnasium.__version__, "
                            "sys.version.split()[0])"], capture_output=True, text=True)
        res["gymnasium"], res["python"] = (p.stdout.split() + ["?", "?"])[:2]

        configs = []  # (key, kind, cfg, cpus)
        for perception, images in (("analytic", False), ("rendered", False), ("rendered", True)):
            for policy in ("shipped", "random"):
                key = f"single/{perception}{'+images' if images else ''}/{policy}"
                configs.append((key, "measure", {
                    "part": "single", "perception": perception, "images": images,
                    "policy": policy, "steps": steps if policy == "random" else 10**9}, "0"))
        for n in VECTOR_SIZES:
            for kind, cpus in (("sync", "0"), ("async", "0"), ("async", "0,1")):
                if cpus == "0,1" and not {0, 1} <= set(cores):
                    continue
                for policy in ("shipped", "random"):
                    key = f"vector/{kind}/{n}/{len(cpus.split(','))}core/{policy}"
                    configs.append((key, "measure", {"part": "vector", "kind": kind, "n": n,
                                                     "policy": policy, "steps": steps}, cpus))
        for perception in ("analytic", "rendered"):
            configs.append((f"cpp/{perception}", "cpp", perception, "0"))

        try:
            heap, robots, clock_hz = reference_copy(tmp)
            ref = {"experiment": REFERENCE_EXPERIMENT, "robots": robots, "clock_hz": clock_hz,
                   "trial": SEED, "full_s": 500, "short_s": REFERENCE_SHORT_S, "walls": [],
                   "cpus": []}
        except (RuntimeError, OSError) as e:
            heap, ref = None, {"error": str(e)}

        runs = {key: [] for key, *_ in configs}
        for rep in range(reps):
            t_rep = time.monotonic()
            for key, kind, cfg, cpus in configs:
                if kind == "measure":
                    r = run_measure(dict(cfg, rep=rep), py, pythonpath, cpus)
                else:
                    r = run_cpp(os.path.join(snap, "bin", "shoal-sim"), cfg, tmp)
                runs[key].append(r)
                if "error" in r:
                    log(f"[rep {rep + 1}/{reps}] {key}: FAILED: {r['error']}")
            if heap and "error" not in ref:
                try:
                    (w, c), (ws, cs) = (run_reference(heap, 500),
                                        run_reference(heap, REFERENCE_SHORT_S))
                    ref["walls"].append([w, ws])
                    ref["cpus"].append([c, cs])
                except (RuntimeError, OSError) as e:
                    ref = {"error": str(e)}
            log(f"repetition {rep + 1}/{reps}: {time.monotonic() - t_rep:.0f} s")
        res["runs"] = runs
        res["results"] = summarise(runs)
        if "error" not in ref:
            events = lambda s: robots * clock_hz * s  # one event: one robot's clock tick
            per = [(w - ws) / (events(500) - events(REFERENCE_SHORT_S)) for w, ws in ref["walls"]]
            ref["event_us"] = 1e6 * median(per)
            ref["all_event_us"] = [1e6 * x for x in per]
            ref["event_cpu_us"] = 1e6 * median([(c - cs) / (events(500) - events(REFERENCE_SHORT_S))
                                                for c, cs in ref["cpus"]])
            # Both robots' ticks: 1 / clock_hz simulated, as one step of Follow-v0 in 5.1.
            ref["tick_us"] = robots * ref["event_us"]
            ref["tick_cpu_us"] = robots * ref["event_cpu_us"]
            ref["full_wall_s"] = median([w for w, _ in ref["walls"]])
        res["reference"] = ref
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    r = res["results"]
    over = {}
    for perception in ("analytic", "rendered"):
        py_e, cpp_e = r.get(f"single/{perception}/shipped", {}), r.get(f"cpp/{perception}", {})
        if "step_us" in py_e and "cycle_us" in cpp_e:
            over[perception] = {"python_step_us": py_e["step_us"],
                                "python_loop_us": py_e["loop_us"],
                                "cpp_cycle_us": cpp_e["cycle_us"],
                                "overhead_us": py_e["step_us"] - cpp_e["cycle_us"],
                                "loop_overhead_us": py_e["loop_us"] - cpp_e["cycle_us"],
                                "python_loop_cpu_us": py_e["loop_cpu_us"],
                                "cpp_cycle_cpu_us": cpp_e["cycle_cpu_us"],
                                "cpu_overhead_us": py_e["loop_cpu_us"] - cpp_e["cycle_cpu_us"],
                                "same_final_state": py_e.get("final_hash") == cpp_e["final_hash"]}
    res["python_overhead"] = over
    res["load_end"] = os.getloadavg()
    res["elapsed_s"] = time.monotonic() - t_start
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(res, f, indent=1)
    for key, e in r.items():
        fig = e.get("steps_per_s") or e.get("cycles_per_s")
        log(f"{key}: " + (f"{fig:.0f} steps/s" if fig else f"not measured: {e.get('error')}"))
    if "event_us" in res["reference"]:
        log(f"reference: {res['reference']['event_us']:.0f} us per robot's tick")
    else:
        log(f"reference: not measured: {res['reference']['error']}")
    log(f"wrote {a.out} in {res['elapsed_s']:.0f} s")
    failed = [k for k, e in r.items() if "error" in e]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
