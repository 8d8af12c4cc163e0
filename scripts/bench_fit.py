#!/usr/bin/python3
"""How long shoal-fit takes (issue 36), for docs/BENCHMARKS.md (scripts/bench_e2e.py renders
it): the synthetic calibration run of test/python/fit_test.py (shoal.fit.synthetic, seed 1: the
robot model of config/bluebot.yaml perturbed by 10-40 % per parameter, the manoeuvres of
config/scenarios/calibration.yaml, about 10 minutes, tracked at 10 Hz with 5 mm noise, depth at
5 Hz) fitted by build/bin/shoal-fit with its default parameters on 2 worker processes, --reps
times. Writes bench-results/fit.json.

  /usr/bin/python3 scripts/bench_fit.py [--build build] [--out bench-results/fit.json]
                                        [--reps 3] [--quick]

Standard library only: the synthetic run is made by the build's venv Python (shoal.fit needs
numpy, scipy and the engine shoal.sim). The figures are shoal-fit's own `fit_wall_s` (reading
the inputs to the written result, plots left out with --no-plots) and the whole process's wall
and CPU time, each the median over the repetitions.
"""
import argparse
import datetime
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEED = 1
JOBS = 2


def log(msg):
    print(f"bench_fit: {msg}", flush=True)


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--out", default=os.path.join(ROOT, "bench-results", "fit.json"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one repetition")
    a = ap.parse_args()
    build = os.path.abspath(a.build)
    reps = 1 if a.quick else a.reps
    venv_py = os.path.join(build, "venv", "bin", "python3")
    fit = os.path.join(build, "bin", "shoal-fit")
    for p in (venv_py, fit):
        if not os.access(p, os.X_OK):
            sys.exit(f"bench_fit: no {p} (make venv; configure with SHOAL_BUILD_SIM)")
    env = dict(os.environ, PYTHONPATH=os.path.join(build, "python"))
    t_start = time.monotonic()
    load_start = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="bench_fit.") as tmp:
        data = os.path.join(tmp, "data")
        log(f"the synthetic calibration run, seed {SEED}")
        made = subprocess.run(
            [venv_py, "-c", "import json, sys, shoal.fit.synthetic as s; "
             "json.dump(s.make(sys.argv[1], int(sys.argv[2])), sys.stdout)", data, str(SEED)],
            env=env, capture_output=True, text=True, check=True)
        run = json.loads(made.stdout)
        runs = []
        for rep in range(reps):
            out = os.path.join(tmp, f"fit{rep}")
            cmd = [fit, "--tracks", run["tracks"], "--fins", run["fins"], "--scenario",
                   run["scenario"], "--out", out, "--jobs", str(JOBS), "--no-plots"]
            cpu0, t0 = children_cpu_s(), time.monotonic()
            r = subprocess.run(cmd, env=env, capture_output=True, text=True)
            wall, cpu = time.monotonic() - t0, children_cpu_s() - cpu0
            if r.returncode != 0:
                sys.exit(f"bench_fit: shoal-fit failed ({r.returncode}):\n{r.stdout}{r.stderr}")
            with open(os.path.join(out, "fit.json")) as f:
                res = json.load(f)
            errors = {}
            for path, true in run["true"].items():
                v = res["parameters"][path]["value"]
                errors[path] = None if v is None else v / true - 1
            runs.append({"fit_wall_s": res["fit_wall_s"], "process_wall_s": wall,
                         "process_cpu_s": cpu, "rms_position_m": res["rms_position_m"],
                         "steps": res["steps"], "rel_error": errors})
            log(f"repetition {rep + 1}/{reps}: fit {res['fit_wall_s']:.1f} s, process "
                f"{wall:.1f} s wall, {cpu:.1f} s CPU")
        with open(run["tracks"]) as f:
            rows = [line.split(",") for line in f.read().splitlines()[1:] if line]
        t = [float(r[0]) for r in rows]
        depths = sum(1 for r in rows if len(r) > 4 and r[4].strip())
    med = lambda k: statistics.median(x[k] for x in runs)
    doc = {
        "command": "/usr/bin/python3 scripts/bench_fit.py" + (" --quick" if a.quick else
                                                              f" --reps {reps}"),
        "date": datetime.datetime.now().strftime("%Y-%m-%d %H:%M"),
        "elapsed_s": time.monotonic() - t_start,
        "load_start": load_start, "load_end": os.getloadavg(),
        "cores": len(os.sched_getaffinity(0)), "jobs": JOBS, "reps": reps, "seed": SEED,
        "scenario": os.path.relpath(run["scenario"], ROOT),
        "tracks_s": t[-1] - t[0], "positions": len(t), "depths": depths,
        "parameters": len(run["true"]),
        "fit_wall_s": med("fit_wall_s"), "process_wall_s": med("process_wall_s"),
        "process_cpu_s": med("process_cpu_s"),
        "all_fit_wall_s": [x["fit_wall_s"] for x in runs],
        "rms_position_m": runs[-1]["rms_position_m"], "steps": runs[-1]["steps"],
        "max_abs_rel_error": max(abs(e) for e in runs[-1]["rel_error"].values()
                                 if e is not None),
        "runs": runs,
    }
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(doc, f, indent=1)
    log(f"median fit {doc['fit_wall_s']:.1f} s for {doc['tracks_s']:.0f} s of tracks; wrote "
        f"{a.out}")


if __name__ == "__main__":
    main()
