"""One run of a study: shoal-sim (in process) or shoal-run (lockstep, in a private network
namespace of its own), then shoal-log metrics, with its status file kept up to date. Used by
the local backend's pool and by Slurm tasks alike.

Test hook: SHOAL_SWEEP_TEST_FAULTS="GLOB:FAULT,..." makes the runs whose id matches GLOB misbehave
on their first attempt (FAULT: fail-once exits 3 at once, hang-once sleeps until stopped). It
exists for the fault tests; nothing else sets it.
"""
import ctypes
import enum
import fnmatch
import json
import os
import shutil
import signal
import socket
import subprocess
import threading
import time

from . import paths
from .layout import LOG_NAME, State, read_status, run_dir, write_json, write_status
from .spec import format_value

FAULTS_ENV = 'SHOAL_SWEEP_TEST_FAULTS'


class Fault(enum.Enum):
    FAIL_ONCE = 'fail-once'
    HANG_ONCE = 'hang-once'


def parse_faults(text):
    out = []
    for item in filter(None, (s.strip() for s in (text or '').split(','))):
        glob, _, kind = item.rpartition(':')
        try:
            out.append((glob, Fault(kind)))
        except ValueError:
            raise ValueError('%s: unknown fault %r in %r (known: %s)' % (
                FAULTS_ENV, kind, item, ', '.join(f.value for f in Fault)))
    return out


def fault_for(run_id, attempt):
    if attempt != 1:
        return None
    for glob, kind in parse_faults(os.environ.get(FAULTS_ENV)):
        if fnmatch.fnmatchcase(run_id, glob):
            return kind
    return None


_libc = ctypes.CDLL(None, use_errno=True)
_SETPRIV = shutil.which('setpriv', path=os.environ.get('PATH', '') + ':/usr/bin:/bin')


def _child_setup():
    _libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG


def _dies_with_us(argv):
    """A run dies with whoever started it (a Slurm task or a shoal-sweep killed with SIGKILL
    leaves no orphan): util-linux's setpriv sets the parent-death signal before it execs the
    command; without it a preexec hook does (less safe beside threads). (argv, preexec_fn)"""
    if _SETPRIV:
        return [_SETPRIV, '--pdeathsig', 'KILL', '--'] + argv, None
    return argv, _child_setup


class Stopper:
    """The live runs of this process, so that a signal stops them all (see stop_all)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.procs = set()
        self.stopping = False
        self.timed_out = False  # the stop is the task's time limit

    def add(self, p):
        with self.lock:
            if self.stopping:
                return False
            self.procs.add(p)
            return True

    def discard(self, p):
        with self.lock:
            self.procs.discard(p)

    def stop_all(self, timed_out=False):
        with self.lock:
            self.stopping = True
            self.timed_out = timed_out
            procs = list(self.procs)
        for p in procs:
            kill_group(p)


STOPPER = Stopper()


def kill_group(p):
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def sim_command(run, log_path, proc_dir):
    """The command line of one run (a lockstep one inside shoal-netns, a private network
    namespace)."""
    common = ['--scenario', run['scenario'], '--seed', str(run['seed']), '--quiet',
              '--log', log_path]
    if run['profile'] != 'default':
        common += ['--profile', run['profile']]
    for k, v in run['set'].items():
        common += ['--set', '%s=%s' % (k, format_value(v))]
    if run['duration_s'] is not None:
        common += ['--duration', repr(run['duration_s'])]
    if run['perception']:
        common += ['--perception', run['perception']]
    if run['log'] == 'none' or run['log'] == 'truth':
        common.append('--no-log-images')
    if run['mode'] == 'lockstep':
        return [paths.exe('shoal-netns'), paths.exe('shoal-run')] + common + ['--out', proc_dir]
    return [paths.exe('shoal-sim'), '--in-process'] + common


def metrics_command(run, log_path):
    cmd = [paths.exe('shoal-log'), 'metrics', log_path, '--json', '--from',
           repr(float(run['metrics_from_s']))]
    if run.get('threshold_m') is not None:
        cmd += ['--threshold', repr(run['threshold_m'])]
    return cmd


def _keep_previous(rd, attempt):
    """The previous attempt's output stays, renamed: nothing recorded is lost."""
    for name in ('stdout.txt', 'stderr.txt', 'status.json'):
        p = os.path.join(rd, name)
        if os.path.exists(p) and attempt > 1:
            base, ext = os.path.splitext(name)
            os.replace(p, os.path.join(rd, '%s.attempt%d%s' % (base, attempt - 1, ext)))
    for name in ('metrics.json', LOG_NAME, LOG_NAME + '.part'):
        p = os.path.join(rd, name)
        if os.path.exists(p):
            os.unlink(p)


def execute(run, out, time_limit_s=None, slurm_job=None):
    """Runs one run to its end; returns its final State. Never raises for the run's own faults."""
    rid = run['run_id']
    rd = run_dir(out, rid)
    os.makedirs(rd, exist_ok=True)
    prev = read_status(out, rid)
    attempt = (prev.get('attempt', 0) if prev else 0) + 1
    _keep_previous(rd, attempt)
    started = time.time()
    base = dict(attempt=attempt, started_unix=started, pid=os.getpid(),
                host=socket.gethostname(), slurm_job=slurm_job, time_limit_s=time_limit_s)
    write_status(out, rid, state=State.RUNNING, **base)

    part = os.path.join(rd, LOG_NAME + '.part')
    cmd = sim_command(run, part, os.path.join(rd, 'procs'))
    fault = fault_for(rid, attempt)
    if fault == Fault.FAIL_ONCE:
        cmd = ['sh', '-c', 'echo "shoal-sweep: test fault fail-once" >&2; exit 3']
    elif fault == Fault.HANG_ONCE:
        cmd = ['sh', '-c', 'echo "shoal-sweep: test fault hang-once" >&2; exec sleep 100000']

    def stopped(state):
        if state == State.TIMEOUT:
            return 'past its time limit (%g s)' % time_limit_s if time_limit_s else \
                'past its Slurm task\'s time limit'
        return 'stopped by a signal to shoal-sweep (%s)' % ('its Slurm task cancelled'
                                                            if slurm_job else 'Ctrl-C or kill')

    def finish(state, exit_status, message=''):
        write_status(out, rid, state=state, exit_status=exit_status, message=message,
                     wall_s=round(time.time() - started, 4), command=cmd, **base)
        return state

    def run_step(argv, stdout, stderr, announce=False):
        """(exit status or None, State or None when it ended by itself)."""
        argv, preexec = _dies_with_us(argv)
        p = subprocess.Popen(argv, stdout=stdout, stderr=stderr, stdin=subprocess.DEVNULL,
                             start_new_session=True, preexec_fn=preexec, cwd=rd)
        if not STOPPER.add(p):
            kill_group(p)
        elif announce:
            write_status(out, rid, state=State.RUNNING, child_pid=p.pid, **base)
        try:
            left = None if time_limit_s is None else \
                max(0.1, time_limit_s - (time.time() - started))
            try:
                rc = p.wait(timeout=left)
            except subprocess.TimeoutExpired:
                kill_group(p)
                p.wait()
                return None, State.TIMEOUT
        finally:
            STOPPER.discard(p)
        if STOPPER.stopping:
            return rc, State.TIMEOUT if STOPPER.timed_out else State.KILLED
        return rc, None

    try:
        with open(os.path.join(rd, 'stdout.txt'), 'w') as so, \
                open(os.path.join(rd, 'stderr.txt'), 'w') as se:
            rc, stop = run_step(cmd, so, se, announce=True)
        if stop is not None:
            return finish(stop, rc, stopped(stop))
        if rc != 0:
            if rc < 0:
                return finish(State.KILLED, rc, 'killed by signal %d' % -rc)
            return finish(State.FAILED, rc, 'exit status %d' % rc)
        mpath = os.path.join(rd, 'metrics.json.part')
        with open(mpath, 'w') as mo, open(os.path.join(rd, 'stderr.txt'), 'a') as se:
            rc, stop = run_step(metrics_command(run, part), mo, se)
        if stop is not None:
            return finish(stop, rc, stopped(stop) + ', during shoal-log metrics')
        if rc != 0:
            return finish(State.FAILED, rc, 'shoal-log metrics: exit status %d' % rc)
        try:
            with open(mpath) as f:
                metrics = json.load(f)
        except ValueError as e:
            return finish(State.FAILED, 0, 'shoal-log metrics wrote no JSON: %s' % e)
        os.unlink(mpath)
        if run['log'] == 'none':
            os.unlink(part)
        else:
            os.replace(part, os.path.join(rd, LOG_NAME))
        write_json(os.path.join(rd, 'metrics.json'), metrics)
        return finish(State.DONE, 0)
    except OSError as e:
        return finish(State.FAILED, None, 'cannot run: %s' % e)
