"""Command line of shoal-sweep."""
import argparse
import collections
import enum
import fcntl
import os
import shutil
import signal
import socket
import sys

from . import layout, results
from .layout import State, finished, read_manifest, read_status, run_dir, state_of
from .spec import SweepError, expand, load_sweep

USAGE = """shoal-sweep run SWEEP.yaml --out DIR [--backend local|slurm] [-j N] [--retries K]
                  [--time-limit S] [--sbatch-arg ARG]... [--chunk N]
       shoal-sweep status DIR
       shoal-sweep collect DIR
       shoal-sweep plot DIR -o FILE.png [--metric COLUMN]... [--x COLUMN]"""

DESCRIPTION = """Runs a study: every combination of a sweep file's scenarios, profiles, --set values
and seeds, on this machine's cores (--backend local, a pool of -j runs) or on a Slurm cluster
(--backend slurm, one job array per attempt). DIR/manifest.jsonl lists the runs with stable ids;
DIR/runs/RUN_ID/ holds each run's status.json, metrics.json, log and output. Rerunning `run` on
the same DIR runs only what is missing or failed. Exit status: 0 all runs done, 1 some runs
failed after the retries (each is listed), 2 bad input, 130/143 interrupted."""


class Backend(enum.Enum):
    LOCAL = 'local'
    SLURM = 'slurm'


class UsageError(Exception):
    pass


def cores():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


def positive_int(s):
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError('expected an integer, got %r' % s)
    if v < 1:
        raise argparse.ArgumentTypeError('expected an integer >= 1, got %d' % v)
    return v


def nonneg_int(s):
    try:
        v = int(s)
    except ValueError:
        raise argparse.ArgumentTypeError('expected an integer, got %r' % s)
    if v < 0:
        raise argparse.ArgumentTypeError('expected an integer >= 0, got %d' % v)
    return v


def positive_float(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError('expected a number of seconds, got %r' % s)
    if not v > 0:
        raise argparse.ArgumentTypeError('expected a number of seconds > 0, got %r' % s)
    return v


def parser():
    p = argparse.ArgumentParser(prog='shoal-sweep', usage=USAGE, description=DESCRIPTION)
    sub = p.add_subparsers(dest='command', metavar='COMMAND')
    r = sub.add_parser(
        'run', prog='shoal-sweep run', help='expand a sweep into DIR and run what is not finished')
    r.add_argument('sweep', metavar='SWEEP.yaml')
    r.add_argument('--out', required=True, metavar='DIR')
    r.add_argument('--backend', default=Backend.LOCAL.value, choices=[b.value for b in Backend])
    r.add_argument('-j', '--jobs', type=positive_int, default=None, metavar='N',
                   help='local: runs at once (default: the cores, %d here); slurm: array tasks '
                        'at once (the %%P of --array; default: no limit)' % cores())
    r.add_argument('--retries', type=nonneg_int, default=1, metavar='K',
                   help='attempts after the first for a run that fails (default 1)')
    r.add_argument('--time-limit', type=positive_float, default=None, metavar='S',
                   help='wall seconds per run (a run past it is stopped: timeout); on Slurm '
                        'also the tasks\' sbatch --time')
    r.add_argument('--sbatch-arg', action='append', default=[], metavar='ARG',
                   help='passed to sbatch as it is, e.g. --sbatch-arg=--partition=short '
                        '(repeatable)')
    r.add_argument('--chunk', type=positive_int, default=None, metavar='N',
                   help='slurm: runs per array task (default: about a minute of work per task)')
    r.add_argument('--quiet', action='store_true', help='no progress lines')
    s = sub.add_parser(
        'status', prog='shoal-sweep status',
        help='counts by state, and what is still running on Slurm')
    s.add_argument('out', metavar='DIR')
    c = sub.add_parser(
        'collect', prog='shoal-sweep collect', help='write DIR/results.csv and DIR/results.json')
    c.add_argument('out', metavar='DIR')
    pl = sub.add_parser(
        'plot', prog='shoal-sweep plot', help='metrics against a swept axis, trials as points with '
                                     'their median')
    pl.add_argument('out', metavar='DIR')
    pl.add_argument('-o', '--output', required=True, metavar='FILE.png')
    pl.add_argument('--metric', action='append', default=[], metavar='COLUMN',
                    help='a column of results.csv, one panel each (repeatable; default: every '
                         "follower's dist_slot_mean_m)")
    pl.add_argument('--x', default=None, metavar='COLUMN',
                    help='the axis: a swept key, seed, profile or scenario (default: the first '
                         'swept key, else the scenario)')
    t = sub.add_parser(
        'task', prog='shoal-sweep task', help='(internal) one Slurm array task of an attempt')
    t.add_argument('out', metavar='DIR')
    t.add_argument('--attempt', type=positive_int, required=True)
    t.add_argument('--index', type=nonneg_int, required=True)
    return p


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt(signum)


def lock_study(out):
    f = open(os.path.join(out, '.lock'), 'w')
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise UsageError('%s: another `shoal-sweep run` is working on this study' % out)
    return f


def pid_alive(pid):
    try:
        os.kill(pid, 0)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:
        return True


def stale(st):
    """A local run left 'running' by a `shoal-sweep run` that died (SIGKILL, power)."""
    return (state_of(st) == State.RUNNING and not st.get('slurm_job')
            and st.get('host') == socket.gethostname() and not pid_alive(st.get('pid', 0)))


def kill_leftovers(pgid):
    """A lockstep run's processes (shoal-run's children, which the parent-death signal does not
    reach) left in its process group when its shoal-sweep died: only shoal's own executables."""
    if not pgid:
        return
    for d in os.listdir('/proc'):
        if not d.isdigit():
            continue
        try:
            with open('/proc/%s/stat' % d) as f:
                fields = f.read().rsplit(')', 1)[1].split()
            exe = os.path.basename(os.readlink('/proc/%s/exe' % d))
        except OSError:
            continue
        if int(fields[2]) == pgid and exe.startswith('shoal-'):
            try:
                os.kill(int(d), signal.SIGKILL)
            except OSError:
                pass


def mark_stale(out, runs):
    for r in runs:
        st = read_status(out, r['run_id'])
        if st and stale(st):
            kill_leftovers(st.get('child_pid'))
            fields = {k: v for k, v in st.items() if k not in ('state', 'updated_utc', 'run_id')}
            fields['message'] = 'its shoal-sweep (pid %s) died while it ran' % st.get('pid')
            layout.write_status(out, r['run_id'], state=State.KILLED, **fields)


def report_failures(out, runs):
    bad = [r for r in runs if not finished(out, r['run_id'])]
    if not bad:
        return 0
    print('shoal-sweep: %d of %d runs did not finish:' % (len(bad), len(runs)), file=sys.stderr)
    for r in bad:
        st = read_status(out, r['run_id'])
        state = state_of(st)
        if state == State.DONE:
            state_text = 'failed (no metrics.json)'
        else:
            state_text = {State.TIMEOUT: 'timed out'}.get(state, state.value)
        ex = st.get('exit_status') if st else None
        print('  %s: %s, exit status %s, attempt %s, output %s' % (
            r['run_id'], state_text, '-' if ex is None else ex,
            st.get('attempt', '-') if st else '-', run_dir(out, r['run_id'])), file=sys.stderr)
        msg = st.get('message') if st else ''
        if msg:
            print('      %s' % msg, file=sys.stderr)
    return 1


def cmd_run(a):
    sw = load_sweep(a.sweep)
    from . import preflight
    preflight.check(sw, a.jobs or cores())
    runs = expand(sw)
    out = os.path.abspath(a.out)
    os.makedirs(os.path.join(out, 'runs'), exist_ok=True)
    lock = lock_study(out)
    try:
        old = None
        try:
            old = read_manifest(out)
        except FileNotFoundError:
            pass
        if old is not None and [r['run_id'] for r in old] != [r['run_id'] for r in runs]:
            print('shoal-sweep: %s: the sweep changed since the last run; the manifest now has '
                  '%d runs (was %d); earlier run directories stay' % (out, len(runs), len(old)),
                  file=sys.stderr)
        layout.write_manifest(out, runs)
        with open(a.sweep, encoding='utf-8') as f:
            layout.write_atomic(os.path.join(out, 'sweep.yaml'), f.read())
        mark_stale(out, runs)
        backend = Backend(a.backend)
        missing = sum(1 for r in runs if not finished(out, r['run_id']))
        if not a.quiet:
            print('shoal-sweep: %s: %d runs, %d to run (%s backend)' % (
                sw.name, len(runs), missing, backend.value), file=sys.stderr, flush=True)
        if backend == Backend.LOCAL:
            from .local import run_local
            run_local(runs, out, a.jobs or cores(), a.retries, a.time_limit, not a.quiet)
        else:
            from .slurm import run_slurm
            run_slurm(runs, out, sw.name, a.jobs, a.retries, a.time_limit, a.sbatch_arg,
                      a.chunk, not a.quiet)
        results.collect(out, runs)
        rc = report_failures(out, runs)
        if rc == 0 and not a.quiet:
            print('shoal-sweep: %d runs done; %s/results.csv' % (len(runs), out), file=sys.stderr)
        return rc
    finally:
        lock.close()


def cmd_status(a):
    out = os.path.abspath(a.out)
    runs = read_manifest(out)
    counts = collections.Counter()
    attempts = collections.Counter()
    running = []
    for r in runs:
        st = read_status(out, r['run_id'])
        state = state_of(st)
        if state == State.DONE and not finished(out, r['run_id']):
            state = State.FAILED
        if st and stale(st):
            state = State.KILLED
        if state == State.RUNNING:
            running.append('%s (%s%s)' % (r['run_id'], st.get('slurm_job') and 'Slurm task %s'
                                          % st['slurm_job'] or 'pid %s' % st.get('pid'),
                                          ', attempt %s' % st.get('attempt')))
        counts[state] += 1
        if st:
            attempts[st.get('attempt', 1)] += 1
    print('%s: %d runs' % (out, len(runs)))
    for s in State:
        if counts[s]:
            print('  %-8s %d' % (s.value, counts[s]))
    for line in running[:20]:
        print('  running: ' + line)
    if len(running) > 20:
        print('  running: ... and %d more' % (len(running) - 20))
    if attempts:
        print('  attempts: ' + ', '.join('%d run%s at attempt %d' % (n, '' if n == 1 else 's', k)
                                         for k, n in sorted(attempts.items())))
    from . import slurm
    if slurm.attempt_dirs(out):
        if not shutil.which('squeue'):
            print('  slurm: squeue not on PATH; cannot tell what is still queued')
        else:
            live = slurm.live_jobs(out)
            if not live:
                print('  slurm: nothing of this study in the queue')
            for job, tasks in sorted(live.items()):
                by = collections.Counter(s for _, s in tasks)
                print('  slurm: job %s: %s' % (job, ', '.join(
                    '%d %s' % (n, s.lower()) for s, n in sorted(by.items()))))
    return 0


def cmd_collect(a):
    out = os.path.abspath(a.out)
    runs = read_manifest(out)
    table = results.collect(out, runs)
    done = sum(1 for row in table if row['state'] == State.DONE.value)
    print('shoal-sweep: %d rows (%d runs done) in %s/results.csv and results.json' % (
        len(table), done, out))
    return 0


def cmd_plot(a):
    from . import plot
    out = os.path.abspath(a.out)
    runs = read_manifest(out)
    table = results.collect(out, runs)
    plot.plot(table, runs, a.output, a.metric, a.x)
    print('shoal-sweep: wrote %s' % a.output)
    return 0


def cmd_task(a):
    from .slurm import task_main
    out = os.path.abspath(a.out)
    return task_main(out, a.attempt, a.index, read_manifest(out))


def main(argv=None):
    p = parser()
    a = p.parse_args(argv)
    if not a.command:
        p.print_help()
        return 2
    signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        return {'run': cmd_run, 'status': cmd_status, 'collect': cmd_collect, 'plot': cmd_plot,
                'task': cmd_task}[a.command](a)
    except SweepError as e:
        print('shoal-sweep: %s' % e, file=sys.stderr)
        return 2
    except (UsageError, FileNotFoundError, ValueError) as e:
        print('shoal-sweep: %s' % e, file=sys.stderr)
        return 2
    except KeyboardInterrupt as e:
        signum = e.args[0] if e.args and isinstance(e.args[0], int) else signal.SIGINT
        print('\nshoal-sweep: interrupted; rerun the same command to finish the study',
              file=sys.stderr)
        return 128 + int(signum)
    except BrokenPipeError:
        # The reader of our output went away (`| head`): nothing more to say.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as e:
        print('shoal-sweep: %s' % e, file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 -- a message, never a traceback
        from .slurm import SlurmError
        what = '' if isinstance(e, SlurmError) else 'internal error: %s: ' % type(e).__name__
        print('shoal-sweep: %s%s' % (what, e), file=sys.stderr)
        return 2
