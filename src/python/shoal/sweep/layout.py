"""A study directory: DIR/manifest.jsonl, DIR/runs/RUN_ID/{status.json, metrics.json, log.lcmlog,
stdout.txt, stderr.txt}. The files are the record of what finished: a run is finished when its
status.json says done and its metrics.json exists. Every JSON file is written atomically
(a temporary file in the same directory, then rename): a reader sees the old file or the new
one, never half of one."""
import enum
import json
import os
import socket
import tempfile
import time


class State(enum.Enum):
    RUNNING = 'running'
    DONE = 'done'
    FAILED = 'failed'    # non-zero exit, or no metrics
    TIMEOUT = 'timeout'  # past its time limit
    KILLED = 'killed'    # stopped by a signal, or its Slurm task vanished
    PENDING = 'pending'  # no status file yet (never in a file)


LOG_NAME = 'log.lcmlog'
MANIFEST = 'manifest.jsonl'


_UMASK = os.umask(0)
os.umask(_UMASK)


def write_atomic(path, text):
    d = os.path.dirname(path) or '.'
    fd, tmp = tempfile.mkstemp(prefix='.' + os.path.basename(path) + '.', dir=d)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)
        with os.fdopen(fd, 'w', encoding='utf-8') as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def write_json(path, obj):
    write_atomic(path, json.dumps(obj, indent=1, sort_keys=True) + '\n')


def read_json(path):
    try:
        with open(path, encoding='utf-8') as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def run_dir(out, run_id):
    return os.path.join(out, 'runs', run_id)


def read_status(out, run_id):
    return read_json(os.path.join(run_dir(out, run_id), 'status.json'))


def write_status(out, run_id, **fields):
    fields.setdefault('host', socket.gethostname())
    fields['updated_utc'] = time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())
    fields['run_id'] = run_id
    fields['state'] = fields['state'].value
    write_json(os.path.join(run_dir(out, run_id), 'status.json'), fields)


def state_of(status):
    if not status:
        return State.PENDING
    try:
        return State(status.get('state'))
    except ValueError:
        return State.FAILED


def finished(out, run_id):
    st = read_status(out, run_id)
    return state_of(st) == State.DONE and os.path.isfile(
        os.path.join(run_dir(out, run_id), 'metrics.json'))


def write_manifest(out, runs):
    write_atomic(os.path.join(out, MANIFEST),
                 ''.join(json.dumps(r, sort_keys=True) + '\n' for r in runs))


def read_manifest(out):
    path = os.path.join(out, MANIFEST)
    try:
        with open(path, encoding='utf-8') as f:
            return [json.loads(line) for line in f if line.strip()]
    except OSError as e:
        raise FileNotFoundError('%s: no study here (%s)' % (out, e.strerror))
    except ValueError as e:
        raise ValueError('%s: unreadable manifest: %s' % (path, e))
