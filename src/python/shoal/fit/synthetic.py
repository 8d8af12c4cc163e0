"""Synthetic ground truth for shoal-fit: a robot model perturbed from the scenario's, run through
the calibration manoeuvres in shoal's own physics, tracked as a lab would track it.

    import shoal.fit.synthetic as syn
    d = syn.make('/tmp/cal', seed=3)   # d['true'][PATH], d['tracks'], d['fins'], d['log'], ...

make() perturbs each parameter of DEFAULT_PARAMETERS (override paths, shoal.fit.params) by 10 to
40 % of its value in the scenario's robot model, with a random sign (the two pectorals always
differ), runs the scenario in process with those values (`--set`), and writes into OUT:

    tracks.csv    t_s,robot,x_m,y_m,z_m,yaw_rad: LED1 from SHOAL_TRUTH at pos_hz with Gaussian
                  noise of pos_noise_m on x and y (an overhead camera); z_m, on the rows at
                  depth_hz only, the robot's pressure-sensor readings (SHOAL_R<id>_DEPTH, noise
                  depth_noise_m); yaw_rad empty unless yaw=True
    fins.csv      t_s,robot,caudal_hz,pectoral_left_hz,pectoral_right_hz,dorsal_hz: every
                  SHOAL_R<id>_FINS command the controller sent (each holds until the next)
    fins.lcmlog   the robot's bus: SHOAL_R<id>_FINS and SHOAL_R<id>_DEPTH, as lcm-logger would
                  record them on a robot
    sim.lcmlog    the whole run, ground truth included
    synthetic.json  what make() returns

The same seed gives the same files. identifiability() is the check that the manoeuvres
determine the parameters: the Fisher information of the sampled positions (finite-difference
sensitivities in shoal.sim.Replay, each segment's start state fitted alongside), as parameter
standard deviations, their correlation and the condition number.

    python -m shoal.fit.synthetic OUT --seed N [--scenario FILE] [--duration S]
    python -m shoal.fit.synthetic --identifiability [--seed N] [--segment-s S]
"""

import argparse
import json
import math
import os
import sys
import zlib

import numpy as np
import yaml

from shoal.fit.params import DEFAULT_PARAMETERS

FIN_COLUMNS = ('caudal_hz', 'pectoral_left_hz', 'pectoral_right_hz', 'dorsal_hz')
# The two pectorals' perturbed forces differ by at least this fraction of the default.
PECTORALS = ('robot.fins.pectoral_left.max_force_n', 'robot.fins.pectoral_right.max_force_n')
PECTORAL_MIN_DIFFERENCE = 0.05


def source_dir():
    """The source tree: $SHOAL_SOURCE_DIR, else the one this build was made from."""
    if os.environ.get('SHOAL_SOURCE_DIR'):
        return os.environ['SHOAL_SOURCE_DIR']
    try:
        from shoal import _build
        return _build.SOURCE_DIR
    except ImportError:
        return os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', '..', '..'))


def calibration_scenario():
    return os.path.join(source_dir(), 'config', 'scenarios', 'calibration.yaml')


def holdout_scenario():
    return os.path.join(source_dir(), 'config', 'scenarios', 'calibration_holdout.yaml')


def _sets(values):
    return ['%s=%r' % (p, float(v)) for p, v in values.items()]


def _lookup(tree, path):
    """The value at a `robot.`-prefixed override path in a robot model's YAML tree."""
    keys = path.split('.')
    if keys[0] != 'robot':
        raise ValueError('%s: not a robot model path (robot.*)' % path)
    node = tree
    for k in keys[1:]:
        if not isinstance(node, dict) or k not in node:
            raise ValueError('%s: no such key in the robot model' % path)
        node = node[k]
    return float(node)


def default_values(scenario=None, paths=DEFAULT_PARAMETERS, profile=None, sets=()):
    """{PATH: value} of the scenario's robot model (after profile and sets)."""
    import shoal.sim
    rp = shoal.sim.Replay(scenario or calibration_scenario(), profile=profile, set=list(sets))
    tree = yaml.safe_load(rp.robot_model_text)
    return {p: _lookup(tree, p) for p in paths}


def perturbed_values(seed, defaults, perturb=(0.1, 0.4)):
    """Each value moved by a fraction in [perturb[0], perturb[1]] of itself, random sign, from
    numpy's Generator seeded with (seed, 0); the two pectorals at least 5 % of their value apart
    (a lab's robot has one weaker pectoral: the fit must not lean on their symmetry)."""
    lo, hi = perturb
    if not 0 <= lo <= hi < 1:
        raise ValueError('perturb = %r: need 0 <= lo <= hi < 1' % (perturb,))
    if int(seed) < 0:
        raise ValueError('seed = %d: must be >= 0' % seed)
    rng = np.random.default_rng([int(seed), 0])
    apart = 2 * hi >= PECTORAL_MIN_DIFFERENCE  # else no draw can set them apart
    out = {}
    for p, v in defaults.items():
        other = {PECTORALS[0]: PECTORALS[1], PECTORALS[1]: PECTORALS[0]}.get(p)
        while True:
            x = v * (1.0 + rng.uniform(lo, hi) * rng.choice((-1.0, 1.0)))
            if not (apart and other in out and
                    abs(x - out[other]) < PECTORAL_MIN_DIFFERENCE * abs(v)):
                break
        out[p] = float(x)
    return out


def _tick_us(scenario_text):
    tree = yaml.safe_load(scenario_text)
    period = (tree.get('perception') or {}).get('period_s')
    return None if period is None else int(round(float(period) * 1e6))


def _write_csv(path, header, rows):
    with open(path, 'w') as f:
        f.write(','.join(header) + '\n')
        for r in rows:
            f.write(','.join(r) + '\n')


def _num(v, fmt):
    return '' if not np.isfinite(v) else fmt % v


def _robot_bus_log(src, dst, robot):
    """Copies a run's SHOAL_R<robot>_FINS and _DEPTH messages into a log of their own."""
    import lcm
    keep = ('SHOAL_R%d_FINS' % robot, 'SHOAL_R%d_DEPTH' % robot)
    out = lcm.EventLog(dst, 'w', overwrite=True)
    try:
        for ev in lcm.EventLog(src, 'r'):
            if ev.channel in keep:
                out.write_event(ev.timestamp, ev.channel, ev.data)
    finally:
        out.close()


def make(out_dir, seed, scenario=None, perturb=(0.1, 0.4), pos_noise_m=0.005, pos_hz=10,
         depth_noise_m=0.005, depth_hz=5, yaw=False, duration_s=None, yaw_noise_rad=0.01,
         true=None, robot=0):
    """Writes a synthetic calibration run into out_dir (see the module's doc) and returns
    {"true": {PATH: value}, "start": {PATH: value}, "tracks", "fins", "log", "sim_log",
    "scenario": paths, "seed", "perturbation": {PATH: fraction}}. `true` replaces the drawn
    values (the same seed draws the same ones whatever the scenario: a held-out run of the same
    robot is make(..., seed, scenario=holdout_scenario()))."""
    import shoal.log
    import shoal.sim
    scenario = os.path.abspath(scenario or calibration_scenario())
    start = default_values(scenario)
    values = dict(true) if true is not None else perturbed_values(seed, start, perturb)
    os.makedirs(out_dir, exist_ok=True)

    # Sample times: every k-th tick. A rate that is no whole number of ticks gets its own clock.
    sets = _sets(values) + ['sim.physics.depth_noise_std_m=%r' % float(depth_noise_m)]
    with open(scenario) as f:
        tick_us = _tick_us(f.read())
    pos_us, depth_us = 1e6 / pos_hz, 1e6 / depth_hz
    if tick_us is None or abs(pos_us / tick_us - round(pos_us / tick_us)) > 1e-9:
        if abs(pos_us - round(pos_us)) > 1e-9 or pos_us < 1e4:
            raise ValueError('pos_hz = %g: its period must be a whole number of microseconds, '
                             'at least 0.01 s' % pos_hz)
        tick_us = int(round(pos_us))
        sets.append('perception.period_s=%r' % (tick_us * 1e-6))
    k_pos = int(round(pos_us / tick_us))
    if abs(depth_us / pos_us - round(depth_us / pos_us)) > 1e-9:
        raise ValueError('depth_hz = %g: must divide pos_hz = %g (depth rows are position '
                         'rows)' % (depth_hz, pos_hz))
    k_depth = k_pos * int(round(depth_us / pos_us))

    sim_log = os.path.join(out_dir, 'sim.lcmlog')
    sim = shoal.sim.Sim(scenario, seed=int(seed), set=sets)
    sim.run(duration_s=duration_s, log=sim_log)
    log = shoal.log.read(sim_log)
    tr = log.truth[log.truth.robot == robot]
    fins = log.fins[log.fins.robot == robot]
    depth = log.depth[log.depth.robot == robot]
    if not len(tr) or not len(fins):
        raise ValueError('%s: no robot %d in the run' % (scenario, robot))
    # Depth readings are taken at the tick, with the truth row of the same utime.
    depth_at = dict(zip(depth.utime.tolist(), depth.depth_m.tolist()))

    if np.any(tr.utime % tick_us):
        raise ValueError('%s: the perception clock is not a fixed %g s (jitter?): the samples '
                         'must fall on its ticks' % (scenario, tick_us * 1e-6))
    ticks = tr.utime // tick_us
    pos_rows = np.nonzero(ticks % k_pos == 0)[0]
    rng = np.random.default_rng([int(seed), 1, zlib.crc32(os.path.basename(scenario).encode())])
    noise = rng.normal(0.0, pos_noise_m, (len(pos_rows), 2))
    yaw_noise = rng.normal(0.0, yaw_noise_rad, len(pos_rows))
    rows = []
    for n, i in enumerate(pos_rows):
        u = int(tr.utime[i])
        z = depth_at.get(u, math.nan) if ticks[i] % k_depth == 0 else math.nan
        yw = math.remainder(tr.yaw_rad[i] + yaw_noise[n], 2 * math.pi) if yaw else math.nan
        rows.append(('%.6f' % (u / 1e6), str(robot), '%.6f' % (tr.x_m[i] + noise[n, 0]),
                     '%.6f' % (tr.y_m[i] + noise[n, 1]), _num(z, '%.6f'), _num(yw, '%.6f')))
    tracks = os.path.join(out_dir, 'tracks.csv')
    _write_csv(tracks, ('t_s', 'robot', 'x_m', 'y_m', 'z_m', 'yaw_rad'), rows)

    fins_csv = os.path.join(out_dir, 'fins.csv')
    _write_csv(fins_csv, ('t_s', 'robot') + FIN_COLUMNS,
               [('%.6f' % (int(u) / 1e6), str(robot)) + tuple('%.17g' % v for v in hz)
                for u, *hz in zip(fins.utime, *(fins[c] for c in FIN_COLUMNS))])
    bus_log = os.path.join(out_dir, 'fins.lcmlog')
    _robot_bus_log(sim_log, bus_log, robot)

    out = {'true': values, 'start': start, 'tracks': tracks, 'fins': fins_csv, 'log': bus_log,
           'sim_log': sim_log, 'scenario': scenario, 'seed': int(seed),
           'perturbation': {p: values[p] / start[p] - 1.0 for p in values}}
    with open(os.path.join(out_dir, 'synthetic.json'), 'w') as f:
        json.dump(out, f, indent=1)
    return out


def _pieces(t_end, segment_s, tick_s):
    """Segment edges: the run cut into near-equal pieces of about segment_s, on ticks."""
    n = max(1, int(round(t_end / segment_s)))
    return np.round(np.linspace(0.0, t_end, n + 1) / tick_s) * tick_s


def identifiability(scenario=None, values=None, paths=DEFAULT_PARAMETERS, segment_s=25.0,
                    pos_noise_m=0.005, pos_hz=10, depth_noise_m=0.005, depth_hz=5, step=1e-3,
                    duration_s=None, from_s=0.0):
    """How well positions sampled as make() samples them determine `paths` (at `values`,
    default the scenario's): the run from from_s on cut into near-equal pieces of about
    segment_s (as shoal-fit cuts a track), the parameters and every piece's start (position,
    yaw, velocity, yaw rate) fitted together. Returns {"paths", "values", "sd": relative
    standard deviations (1 sigma, a fraction of the value), "correlation", "condition" (of the
    information on the parameters once the starts are fitted, scaled to unit diagonal),
    "segments", "segment_s"}."""
    import shoal.log
    import shoal.sim
    import tempfile
    scenario = os.path.abspath(scenario or calibration_scenario())
    base = default_values(scenario, paths)
    values = dict(base if values is None else values)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, 'run.lcmlog')
        shoal.sim.Sim(scenario, seed=0, set=_sets(values)).run(duration_s=duration_s, log=path)
        log = shoal.log.read(path)
    tr, fn = log.truth[log.truth.robot == 0], log.fins[log.fins.robot == 0]
    fin_t = np.asarray(fn.time_s, float)
    fins = np.stack([fn[c] for c in FIN_COLUMNS], axis=1).astype(float)
    tick_s = float(tr.time_s[1] - tr.time_s[0])
    edges = from_s + _pieces(float(tr.time_s[-1]) - from_s, segment_s, tick_s)

    replays = {}

    def replay(j, sign):
        if (j, sign) not in replays:
            v = dict(values)
            if j is not None:
                v[paths[j]] *= 1.0 + sign * step
            replays[(j, sign)] = shoal.sim.Replay(scenario, set=_sets(v))
        return replays[(j, sign)]

    npar = len(paths)
    info = np.zeros((npar, npar))
    cross, own = [], []
    state_steps = np.array([1e-3, 1e-3, 1e-3, 1e-3, 1e-4, 1e-4, 1e-4, 1e-4])
    # Weak priors on the starts (1 m, 10 rad, 1 m/s, 1 rad/s): a robot at rest has no heading to
    # see, and without them that start would make the information singular.
    prior = np.diag(1.0 / np.array([1.0, 1.0, 1.0, 10.0, 1.0, 1.0, 1.0, 1.0]) ** 2)
    for a, b in zip(edges[:-1], edges[1:]):
        k = int(round(a / tick_s))
        s0 = np.array([tr.x_m[k], tr.y_m[k], tr.z_m[k], tr.yaw_rad[k], tr.vx_mps[k],
                       tr.vy_mps[k], tr.vz_mps[k], tr.yaw_rate_rps[k]])
        ts = np.arange(a + 1.0 / pos_hz, b + 1e-9, 1.0 / pos_hz)
        zrow = np.isclose(np.mod(np.round((ts - a) * depth_hz, 9), 1.0), 0.0)

        def obs(r, s):
            o = r.run(0, s, a, fin_t, fins, ts)
            return np.concatenate([o[:, 0] / pos_noise_m, o[:, 1] / pos_noise_m,
                                   o[zrow, 2] / depth_noise_m])

        jp = np.stack([(obs(replay(j, 1), s0) - obs(replay(j, -1), s0)) / (2 * step)
                       for j in range(npar)], axis=1)
        js = []
        for i, h in enumerate(state_steps):
            d = np.eye(8)[i] * h
            # At the surface (z = 0) the start cannot go higher: a one-sided difference there.
            lo = s0 - d if i != 2 or s0[2] >= h else s0
            js.append((obs(replay(None, 0), s0 + d) - obs(replay(None, 0), lo)) /
                      (s0[i] + h - lo[i]))
        js = np.stack(js, axis=1)
        info += jp.T @ jp
        cross.append(jp.T @ js)
        own.append(js.T @ js + prior)
    # The starts marginalised out: the Schur complement, piece by piece.
    schur = info - sum(c @ np.linalg.solve(o, c.T) for c, o in zip(cross, own))
    cov = np.linalg.inv(schur)
    sd = np.sqrt(np.diag(cov))
    corr = cov / np.outer(sd, sd)
    d = np.sqrt(np.diag(schur))
    ev = np.linalg.eigvalsh(schur / np.outer(d, d))
    return {'paths': list(paths), 'values': [values[p] for p in paths], 'sd': sd.tolist(),
            'correlation': corr.tolist(), 'condition': float(math.sqrt(ev[-1] / ev[0])),
            'segments': len(edges) - 1, 'segment_s': float(edges[1] - edges[0])}


SHORT = {'robot.fins.pectoral_left.max_force_n': 'pec_left',
         'robot.fins.pectoral_right.max_force_n': 'pec_right',
         'robot.drag.surge_cd_forward': 'surge_fwd', 'robot.drag.surge_cd_backward': 'surge_back',
         'robot.body.net_buoyancy_n': 'buoyancy'}


def _short(path):
    if path in SHORT:
        return SHORT[path]
    parts = path.split('.')
    return parts[2] if parts[1] == 'fins' else parts[-1].replace('_cd', '')


def format_identifiability(r):
    names = [_short(p) for p in r['paths']]
    w = max(9, max(len(n) for n in names) + 1)
    lines = ['%d segments of %.1f s; condition number %.1f' % (r['segments'], r['segment_s'],
                                                              r['condition'])]
    lines.append('%-*s %12s %10s %10s' % (w, 'parameter', 'value', 'sd %', '95 %'))
    for n, v, s in zip(names, r['values'], r['sd']):
        lines.append('%-*s %12.5g %10.3f %10.3f' % (w, n, v, 100 * s, 196 * s))
    lines.append('correlation:')
    lines.append(' ' * w + ''.join('%*s' % (w, n[:w - 1]) for n in names))
    corr = np.array(r['correlation'])
    for n, row in zip(names, corr):
        lines.append('%-*s' % (w, n) + ''.join('%+*.3f' % (w, x) for x in row))
    off = np.abs(corr - np.eye(len(names)))
    i, j = np.unravel_index(off.argmax(), off.shape)
    lines.append('largest |correlation| %.3f (%s, %s)' % (off[i, j], names[i], names[j]))
    return '\n'.join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(
        prog='python -m shoal.fit.synthetic',
        description='Synthetic calibration tracks from a perturbed robot model (shoal-fit\'s '
                    'ground truth), or the identifiability of the calibration manoeuvres.')
    ap.add_argument('out', nargs='?', help='directory for tracks.csv, fins.csv, fins.lcmlog')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--scenario', help='default: config/scenarios/calibration.yaml')
    ap.add_argument('--duration', type=float, help='seconds (default: the scenario\'s)')
    ap.add_argument('--perturb', type=float, nargs=2, default=(0.1, 0.4), metavar=('LO', 'HI'))
    ap.add_argument('--yaw', action='store_true', help='write yaw_rad too (0.01 rad noise)')
    ap.add_argument('--identifiability', action='store_true',
                    help='print the parameters\' standard deviations and correlation instead; '
                    'with --seed N > 0 at that seed\'s perturbed model, else at the scenario\'s')
    ap.add_argument('--segment-s', type=float, default=25.0)
    ap.add_argument('--fit', help='parameters (override paths, comma separated) for '
                    '--identifiability (default: shoal-fit\'s default set)')
    a = ap.parse_args(argv)
    try:
        if a.identifiability:
            paths = tuple(a.fit.split(',')) if a.fit else DEFAULT_PARAMETERS
            values = None
            if a.seed > 0:
                values = perturbed_values(a.seed, default_values(a.scenario, paths), a.perturb)
            print(format_identifiability(identifiability(a.scenario, values, paths,
                                                         a.segment_s, duration_s=a.duration)))
            return 0
        if not a.out:
            ap.error('give OUT (or --identifiability)')
        d = make(a.out, a.seed, a.scenario, tuple(a.perturb), yaw=a.yaw, duration_s=a.duration)
    except (ValueError, OSError) as e:
        sys.stderr.write('shoal.fit.synthetic: %s\n' % e)
        return 1
    for p in d['true']:
        print('%-42s %12.6g  (%+.1f %%)' % (p, d['true'][p], 100 * d['perturbation'][p]))
    print('wrote %s, %s, %s' % (d['tracks'], d['fins'], d['log']))
    return 0


if __name__ == '__main__':
    sys.exit(main())
