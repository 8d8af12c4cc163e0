"""The local backend: a pool of -j workers, each waiting on one run's processes (shoal-sim or
shoal-run, then shoal-log), so that every core runs a simulation. A run that fails is resubmitted
at once while it has retries left."""
import concurrent.futures as cf
import sys

from .layout import State, finished
from .runner import STOPPER, execute


def run_local(runs, out, jobs, retries, time_limit_s, progress=True):
    todo = [r for r in runs if not finished(out, r['run_id'])]
    if not todo:
        return 0
    tty = sys.stderr.isatty()
    tries = {}
    done = [0]
    total = len(todo)
    with cf.ThreadPoolExecutor(max_workers=jobs, thread_name_prefix='run') as ex:
        futs = {}

        def submit(r):
            tries[r['run_id']] = tries.get(r['run_id'], 0) + 1
            futs[ex.submit(execute, r, out, time_limit_s)] = r

        for r in todo:
            submit(r)
        try:
            while futs:
                ready, _ = cf.wait(list(futs), return_when=cf.FIRST_COMPLETED)
                for f in ready:
                    r = futs.pop(f)
                    state = f.result()
                    if state == State.DONE:
                        done[0] += 1
                    elif tries[r['run_id']] <= retries:
                        print('shoal-sweep: %s %s (attempt %d), retrying'
                              % (r['run_id'], state.value, tries[r['run_id']]), file=sys.stderr)
                        submit(r)
                    if progress and tty:
                        print('\rshoal-sweep: %d/%d runs done' % (done[0], total), end='',
                              file=sys.stderr, flush=True)
                    elif progress and done[0] * 10 // total != (done[0] - 1) * 10 // total \
                            and state == State.DONE:
                        print('shoal-sweep: %d/%d runs done' % (done[0], total),
                              file=sys.stderr, flush=True)
        except BaseException:
            STOPPER.stop_all()
            for f in futs:
                f.cancel()
            raise
        finally:
            if progress and tty:
                print(file=sys.stderr)
    return len(todo)
