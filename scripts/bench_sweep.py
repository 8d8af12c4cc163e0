#!/usr/bin/python3
"""Benchmarks of shoal-sweep (issue 14), for docs/BENCHMARKS.md (scripts/bench_e2e.py renders
them): the local backend's efficiency on config/sweeps/paper_5_1.yaml with analytic and with
rendered perception (study wall time against the sum of its runs' wall times over the cores),
the Slurm backend's overhead per array task on a real single-node Slurm
(test/sweep/slurm_cluster.sh), and a run's log size for each `log:` choice. Medians over --reps.
Writes bench-results/sweep.json.

  scripts/bench_sweep.py [--build build] [--reps 3] [--out bench-results/sweep.json]
"""
import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SLURM_TASKS = 20


def sweep_text(name, scenarios, seeds, duration, perception, log, mode='in-process'):
    scen = ', '.join(os.path.join(ROOT, 'config', 'scenarios', s + '.yaml') for s in scenarios)
    return (f'name: {name}\nscenarios: [{scen}]\nseeds: {{count: {seeds}, first: 0}}\n'
            f'duration_s: {duration}\nmode: {mode}\nperception: {perception}\nlog: {log}\n'
            f'metrics_from_s: {min(200, duration / 2)}\n')


def run_study(sweep, sweep_file, out, args):
    """(study wall s, [run wall s]) of one `shoal-sweep run`."""
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.monotonic()
    p = subprocess.run([sweep, 'run', sweep_file, '--out', out, '--quiet'] + args,
                       capture_output=True, text=True)
    wall = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f'bench_sweep: shoal-sweep run {sweep_file} failed:\n{p.stderr}')
    walls = [json.load(open(f))['wall_s'] for f in glob.glob(out + '/runs/*/status.json')]
    return wall, walls


def cores():
    return len(os.sched_getaffinity(0))


def local_part(a, sweep, tmp):
    res = {}
    paper = os.path.join(ROOT, 'config', 'sweeps', 'paper_5_1.yaml')
    for perception in ('analytic', 'rendered'):
        f = os.path.join(tmp, f'paper_5_1_{perception}.yaml')
        with open(paper) as src, open(f, 'w') as dst:
            text = src.read().replace('../scenarios/', os.path.join(ROOT, 'config', 'scenarios') + '/')
            dst.write(text.replace('perception: analytic', f'perception: {perception}'))
        reps = []
        for _ in range(a.reps):
            wall, walls = run_study(sweep, f, os.path.join(tmp, 'study'), [])
            reps.append({'wall_s': wall, 'sum_run_s': sum(walls), 'runs': len(walls),
                         'efficiency': wall / (sum(walls) / cores())})
            print(f'bench_sweep: paper_5_1 {perception}: {len(walls)} runs, study {wall:.1f} s, '
                  f'runs {sum(walls):.1f} s, efficiency {reps[-1]["efficiency"]:.3f}', flush=True)
        res[perception] = {k: statistics.median(r[k] for r in reps)
                           for k in ('wall_s', 'sum_run_s', 'efficiency')}
        res[perception]['runs'] = reps[0]['runs']
        res[perception]['reps'] = len(reps)
        res[perception]['all_efficiency'] = [r['efficiency'] for r in reps]
    return res


def log_part(a, sweep, tmp):
    """Bytes per run directory and per log for each `log:` choice, 2 runs of 500 s each."""
    res = {}
    for perception in ('analytic', 'rendered'):
        for log in ('none', 'truth', 'all'):
            f = os.path.join(tmp, f'log_{perception}_{log}.yaml')
            with open(f, 'w') as fh:
                fh.write(sweep_text(f'log_{log}', ['5_1_inside_tanh'], 2, 500, perception, log))
            out = os.path.join(tmp, 'logs')
            run_study(sweep, f, out, [])
            logs = [os.path.getsize(p) for p in glob.glob(out + '/runs/*/log.lcmlog')]
            dirs = [sum(os.path.getsize(os.path.join(d, n)) for n in os.listdir(d))
                    for d in glob.glob(out + '/runs/*')]
            res[f'{perception}/{log}'] = {'log_bytes': statistics.median(logs) if logs else 0,
                                          'dir_bytes': statistics.median(dirs)}
            print(f'bench_sweep: log {log}, {perception}: {res[perception + "/" + log]}', flush=True)
            shutil.rmtree(out)
    return res


def slurm_inner(a):
    """Under test/sweep/slurm_cluster.sh: SLURM_TASKS tiny runs, one per array task, then all in
    one task; overhead per task = (study wall x CPUs in use - sum of run walls) / tasks."""
    sweep = os.path.join(a.build, 'bin', 'shoal-sweep')
    tmp = tempfile.mkdtemp(prefix='shoal-bench-slurm-')
    try:
        f = os.path.join(tmp, 'tiny.yaml')
        with open(f, 'w') as fh:
            fh.write(sweep_text('tiny', ['5_1_inside_tanh'], SLURM_TASKS, 20, 'analytic', 'none'))
        cpus = cores()
        reps = []
        for _ in range(a.reps):
            wall, walls = run_study(sweep, f, os.path.join(tmp, 'study'),
                                    ['--backend', 'slurm', '--chunk', '1'])
            one, walls1 = run_study(sweep, f, os.path.join(tmp, 'study1'),
                                    ['--backend', 'slurm', '--chunk', str(SLURM_TASKS)])
            reps.append({'wall_s': wall, 'sum_run_s': sum(walls),
                         'per_task_s': (wall * min(cpus, SLURM_TASKS) - sum(walls)) / SLURM_TASKS,
                         'one_task_wall_s': one, 'one_task_sum_run_s': sum(walls1)})
            print(f'bench_sweep: slurm: {SLURM_TASKS} tasks in {wall:.1f} s '
                  f'(runs {sum(walls):.2f} s), one task of {SLURM_TASKS} runs in {one:.1f} s',
                  flush=True)
        res = {k: statistics.median(r[k] for r in reps) for k in reps[0]}
        res.update(tasks=SLURM_TASKS, cpus=cpus, reps=len(reps))
        with open(a.slurm_inner, 'w') as fh:
            json.dump(res, fh)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--build', default=os.path.join(ROOT, 'build'))
    ap.add_argument('--reps', type=int, default=3)
    ap.add_argument('--out', default=os.path.join(ROOT, 'bench-results', 'sweep.json'))
    ap.add_argument('--slurm-inner', help=argparse.SUPPRESS)
    a = ap.parse_args()
    a.build = os.path.abspath(a.build)
    if a.slurm_inner:
        return slurm_inner(a)
    sweep = os.path.join(a.build, 'bin', 'shoal-sweep')
    if not os.access(sweep, os.X_OK):
        sys.exit(f'bench_sweep: {sweep} missing: build first (make build)')
    tmp = tempfile.mkdtemp(prefix='shoal-bench-sweep-')
    t0 = time.monotonic()
    try:
        res = {'cores': cores(), 'reps': a.reps}
        res['local'] = local_part(a, sweep, tmp)
        res['logs'] = log_part(a, sweep, tmp)
        inner = os.path.join(tmp, 'slurm.json')
        p = subprocess.run(['bash', os.path.join(ROOT, 'test', 'sweep', 'slurm_cluster.sh'),
                            sys.executable, os.path.abspath(__file__), '--build', a.build,
                            '--reps', str(a.reps), '--slurm-inner', inner], cwd=ROOT,
                           env=dict(os.environ,
                                    SHOAL_BIN=os.path.join(os.path.abspath(a.build), 'bin')))
        res['slurm'] = json.load(open(inner)) if p.returncode == 0 and os.path.exists(inner) \
            else {'error': 'the single-node Slurm did not start (see the output above)'}
        res['elapsed_s'] = time.monotonic() - t0
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, 'w') as fh:
        json.dump(res, fh, indent=1)
    print(f'bench_sweep: wrote {a.out} ({res["elapsed_s"]:.0f} s)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
