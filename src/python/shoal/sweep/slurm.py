"""The Slurm backend: one `sbatch --array=0-N%P` per attempt; array task i runs chunk i of the
runs still missing (`shoal-sweep task DIR --attempt A --index i`), which writes their status
files. State comes from those files and `squeue`, never from sacct: a run left 'running' once
its task is gone from the queue was killed (or, past its time limit, timed out).

DIR/slurm/attempt-A/: tasks.json (the chunks and limits), task.sh, job_id, task-<i>.out.
"""
import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import time

from . import paths
from .layout import State, finished, read_json, read_status, state_of, write_atomic, \
    write_json, write_status

# Per run, before it has been measured: seconds of wall time per simulated second and robot.
COST_ANALYTIC_S = 0.0002
COST_RENDERED_S = 0.001
COST_LOCKSTEP_S = 0.003
TASK_TARGET_S = 60.0   # a task should last about this long: Slurm costs ~1 s per task
MAX_TASKS = 1000


class SlurmError(Exception):
    pass


def need(cmd):
    p = shutil.which(cmd)
    if not p:
        raise SlurmError('%s not found on PATH: --backend slurm needs Slurm\'s client commands '
                         '(sbatch, squeue)' % cmd)
    return p


def estimate_run_s(run):
    """A guess at one run's wall time, to size chunks; startup included."""
    dur = run['duration_s'] or 500.0
    per = COST_LOCKSTEP_S if run['mode'] == 'lockstep' else (
        COST_RENDERED_S if run['perception'] == 'rendered' else COST_ANALYTIC_S)
    return 0.1 + dur * per * 3


def auto_chunk(todo, jobs=None):
    """Runs per task: enough for a task of about TASK_TARGET_S, at most MAX_TASKS tasks, and
    with -j, at least -j tasks."""
    est = sum(estimate_run_s(r) for r in todo) / max(1, len(todo))
    c = max(1, int(TASK_TARGET_S // est), math.ceil(len(todo) / MAX_TASKS))
    if jobs:
        c = min(c, math.ceil(len(todo) / jobs))
    return max(1, min(c, len(todo)))


def attempt_dirs(out):
    base = os.path.join(out, 'slurm')
    if not os.path.isdir(base):
        return []
    names = [n for n in os.listdir(base) if n.startswith('attempt-') and n[8:].isdigit()]
    return [os.path.join(base, n) for n in sorted(names, key=lambda n: int(n[8:]))]


def squeue(job_ids):
    """{job id: [(array task id or '', state)]} of the given jobs still in the queue."""
    if not job_ids:
        return {}
    for tries in range(5):
        p = subprocess.run([need('squeue'), '-h', '-r', '-j', ','.join(job_ids),
                            '-o', '%F|%K|%T'], capture_output=True, text=True)
        if p.returncode == 0:
            live = {}
            for line in p.stdout.splitlines():
                parts = line.strip().split('|')
                if len(parts) == 3:
                    live.setdefault(parts[0], []).append((parts[1], parts[2]))
            return live
        if 'Invalid job id' in p.stderr:
            # Some gone from the controller already: ask one by one.
            if len(job_ids) > 1:
                live = {}
                for j in job_ids:
                    live.update(squeue([j]))
                return live
            return {}
        time.sleep(1 + tries)
    raise SlurmError('squeue keeps failing: %s' % p.stderr.strip())


def live_jobs(out):
    ids = []
    for d in attempt_dirs(out):
        try:
            with open(os.path.join(d, 'job_id')) as f:
                ids.append(f.read().strip())
        except OSError:
            pass
    return squeue(ids) if ids and shutil.which('squeue') else {}


def wait_for(job_id, out, todo_ids, progress=True):
    t0 = time.time()
    last = None
    while True:
        live = squeue([job_id]).get(job_id, [])
        if not live:
            break
        if progress:
            n_done = sum(1 for i in todo_ids if finished(out, i))
            running = sum(1 for _, s in live if s == 'RUNNING')
            line = ('shoal-sweep: job %s: %d tasks queued or running (%d running), '
                    '%d/%d runs done' % (job_id, len(live), running, n_done, len(todo_ids)))
            if line != last:
                print(line, file=sys.stderr, flush=True)
                last = line
        time.sleep(min(5.0, 0.5 + (time.time() - t0) / 20))


def reconcile(out, todo, job_id, time_limit_s):
    """After job_id left the queue: its runs still 'running' have no task any more."""
    for r in todo:
        st = read_status(out, r['run_id'])
        if state_of(st) != State.RUNNING or \
                not str(st.get('slurm_job', '')).startswith(job_id + '_'):
            continue
        elapsed = time.time() - st.get('started_unix', time.time())
        over = time_limit_s is not None and elapsed >= time_limit_s
        state = State.TIMEOUT if over else State.KILLED
        fields = {k: v for k, v in st.items() if k not in ('state', 'updated_utc', 'run_id')}
        fields.update(exit_status=None, wall_s=round(elapsed, 4), message=(
            'its Slurm task %s left the queue while the run was running (%s)' % (
                st.get('slurm_job'), 'past its time limit' if over else
                'killed: scancel, a node failure or the task time limit')))
        write_status(out, r['run_id'], state=state, **fields)


def task_time(chunk_len, time_limit_s):
    """sbatch --time for a task of chunk_len runs, in minutes (None: the partition's default)."""
    if time_limit_s is None:
        return None
    return max(1, math.ceil((chunk_len * (time_limit_s + 5) + 60) / 60))


def submit(out, name, todo, chunk, jobs, time_limit_s, sbatch_args):
    dirs = attempt_dirs(out)
    n = int(os.path.basename(dirs[-1])[8:]) + 1 if dirs else 1
    adir = os.path.join(out, 'slurm', 'attempt-%d' % n)
    os.makedirs(adir)
    chunks = [[r['run_id'] for r in todo[i:i + chunk]] for i in range(0, len(todo), chunk)]
    minutes = task_time(chunk, time_limit_s)
    write_json(os.path.join(adir, 'tasks.json'), {
        'attempt': n, 'chunks': chunks, 'time_limit_s': time_limit_s,
        'task_time_min': minutes})
    task = os.path.join(adir, 'task.sh')
    write_atomic(task, '#!/bin/sh\n# One array task of attempt %d of the study in %s.\n'
                 'exec %s task %s --attempt %d --index "$SLURM_ARRAY_TASK_ID"\n' % (
                     n, out, shlex.quote(paths.exe('shoal-sweep')), shlex.quote(out), n))
    os.chmod(task, 0o755)
    throttle = min(jobs, len(chunks)) if jobs else len(chunks)
    cmd = [need('sbatch'), '--parsable', '--array=0-%d%%%d' % (len(chunks) - 1, throttle),
           '--job-name=shoal-sweep-%s' % name, '--output=%s' % os.path.join(adir, 'task-%a.out'),
           '--chdir=%s' % out]
    if minutes is not None:
        cmd.append('--time=%d' % minutes)
    cmd += list(sbatch_args) + [task]
    write_atomic(os.path.join(adir, 'sbatch.txt'), ' '.join(shlex.quote(c) for c in cmd) + '\n')
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SlurmError('sbatch failed (exit %d): %s\n  command: %s' % (
            p.returncode, p.stderr.strip(), ' '.join(shlex.quote(c) for c in cmd)))
    job_id = p.stdout.strip().split(';')[0]
    if not job_id.isdigit():
        raise SlurmError('sbatch printed no job id: %r' % p.stdout)
    write_atomic(os.path.join(adir, 'job_id'), job_id + '\n')
    print('shoal-sweep: attempt %d: job %s, %d tasks of up to %d runs (%d missing runs)' % (
        n, job_id, len(chunks), chunk, len(todo)), file=sys.stderr, flush=True)
    return job_id


def run_slurm(runs, out, name, jobs, retries, time_limit_s, sbatch_args, chunk=None,
              progress=True):
    need('sbatch')
    need('squeue')
    # A job of an earlier `run` still in the queue: let it finish rather than submit twice.
    for job_id in live_jobs(out):
        print('shoal-sweep: job %s of an earlier run is still queued; waiting for it' % job_id,
              file=sys.stderr)
        wait_for(job_id, out, [r['run_id'] for r in runs], progress)
    # Runs left 'running' by the jobs of earlier attempts, now gone from the queue.
    for d in attempt_dirs(out):
        try:
            with open(os.path.join(d, 'job_id')) as f:
                reconcile(out, runs, f.read().strip(), time_limit_s)
        except OSError:
            pass
    submitted = 0
    for _ in range(retries + 1):
        todo = [r for r in runs if not finished(out, r['run_id'])]
        if not todo:
            break
        c = chunk or auto_chunk(todo, jobs)
        job_id = submit(out, name, todo, c, jobs, time_limit_s, sbatch_args)
        submitted += len(todo)
        try:
            wait_for(job_id, out, [r['run_id'] for r in todo], progress)
        except KeyboardInterrupt:
            print('\nshoal-sweep: job %s stays in Slurm\'s queue: `scancel %s` to stop it; the '
                  'same `shoal-sweep run` waits for it' % (job_id, job_id), file=sys.stderr)
            raise
        reconcile(out, todo, job_id, time_limit_s)
    return submitted


def task_main(out, attempt, index, manifest):
    """One array task: its chunk's runs, one after the other (or -c of them at once)."""
    from .runner import STOPPER, execute
    import concurrent.futures as cf
    import signal
    spec = read_json(os.path.join(out, 'slurm', 'attempt-%d' % attempt, 'tasks.json'))
    if not spec or index >= len(spec['chunks']):
        print('shoal-sweep task: no chunk %d in attempt %d of %s' % (index, attempt, out),
              file=sys.stderr)
        return 2
    by_id = {r['run_id']: r for r in manifest}
    job = '%s_%s' % (os.environ.get('SLURM_ARRAY_JOB_ID', 'nojob'), index)
    t0 = time.time()
    limit_s = spec['task_time_min'] * 60 if spec.get('task_time_min') else None

    def on_term(signum, frame):
        # Slurm's time limit sends SIGTERM too: tell it from scancel by the clock.
        over = limit_s is not None and time.time() - t0 >= limit_s - 5
        STOPPER.stop_all(timed_out=over)

    signal.signal(signal.SIGTERM, on_term)
    todo = [by_id[i] for i in spec['chunks'][index] if i in by_id and not finished(out, i)]
    cpus = int(os.environ.get('SLURM_CPUS_PER_TASK', '1') or 1)
    bad = 0
    with cf.ThreadPoolExecutor(max_workers=max(1, cpus)) as ex:
        for state in ex.map(lambda r: State.KILLED if STOPPER.stopping else
                            execute(r, out, spec['time_limit_s'], job), todo):
            bad += state != State.DONE
    return 0 if bad == 0 else 1
