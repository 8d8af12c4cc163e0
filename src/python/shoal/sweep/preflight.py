"""Before anything runs: shoal-sim loads every scenario with every profile, and with each swept
value, so that a typo in a --set key or a bad value is a named error in the sweep file rather
than a study of failed runs."""
import concurrent.futures as cf
import subprocess

from . import paths
from .spec import SweepError, format_value


def _load(scenario, profile, sets):
    cmd = [paths.exe('shoal-sim'), '--scenario', scenario, '--in-process', '--seed', '0',
           '--duration', '0.001', '--perception', 'analytic', '--quiet']
    if profile != 'default':
        cmd += ['--profile', profile]
    for k, v in sets:
        cmd += ['--set', '%s=%s' % (k, format_value(v))]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        raise SweepError('cannot run %s: %s (build shoal first)' % (cmd[0], e.strerror))
    if p.returncode == 0:
        return None
    msg = p.stderr.strip().splitlines()
    msg = msg[-1] if msg else 'exit status %d' % p.returncode
    for prefix in ('shoal-sim: config error: ', 'shoal-sim: '):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    return msg


def check(sw, jobs=2):
    checks = []  # (key of the sweep file, scenario, profile, sets)
    for i, scen in enumerate(sw.scenarios):
        for j, prof in enumerate(sw.profiles):
            key = 'profiles[%d]' % j if prof != 'default' else 'scenarios[%d]' % i
            checks.append((key, scen, prof, []))
    for path, values in sw.sets:
        for i, v in enumerate(values):
            for scen in sw.scenarios:
                checks.append(('set.%s[%d]' % (path, i), scen, sw.profiles[0], [(path, v)]))
    with cf.ThreadPoolExecutor(max_workers=jobs) as ex:
        found = list(ex.map(lambda c: _load(c[1], c[2], c[3]), checks))
    for (key, scen, prof, sets), msg in zip(checks, found):
        if msg:
            raise SweepError('%s:%d: %s: %s' % (sw.file, sw.lines.get(key, 1), key, msg))
