"""shoal-fit (shoal.fit): bad input is refused with the file and line, and the fit recovers a
perturbed robot model from synthetic calibration tracks (shoal.fit.synthetic).

The recovery runs over the issue's five seeded perturbations (seeds 1-5, some 30-50 s of
fitting each on 2 cores; the fits' table is printed with -s); SHOAL_FIT_SEEDS=1 runs one:

    SHOAL_FIT_SEEDS=1 build/venv/bin/python3 -m pytest -q -s test/python/fit_test.py
"""
import json
import math
import os
import subprocess

import numpy as np
import pytest
import yaml

SOURCE = os.environ.get('SHOAL_SOURCE_DIR', os.getcwd())
BIN = os.environ.get('SHOAL_BIN_DIR', os.path.join(SOURCE, 'build', 'bin'))
FIT = os.path.join(BIN, 'shoal-fit')
SCENARIO = os.path.join(SOURCE, 'config', 'scenarios', 'calibration.yaml')
SEEDS = [int(s) for s in os.environ.get('SHOAL_FIT_SEEDS', '1,2,3,4,5').split(',')
         if s.strip()]

TRACKS = 't_s,robot,x_m,y_m,z_m,yaw_rad'
FINS = 't_s,robot,caudal_hz,pectoral_left_hz,pectoral_right_hz,dorsal_hz'


def shoal_fit(*args, timeout=900):
    return subprocess.run([FIT, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


# -- bad input --------------------------------------------------------------------------------

def track_rows(n=400, speed=0.1, dt=0.1, x0=-1.0):
    """A robot swimming along x at `speed`, tracked at 1/dt Hz, depth on every other row."""
    rows = []
    for i in range(n):
        t = i * dt
        z = '%.4f' % 1.0 if i % 2 == 0 else ''
        rows.append('%.3f,0,%.5f,0.00000,%s,' % (t, x0 + speed * t, z))
    return rows


def write_inputs(tmp_path, tracks, fins=None, tracks_header=TRACKS):
    tp, fp = tmp_path / 'tracks.csv', tmp_path / 'fins.csv'
    tp.write_text('\n'.join([tracks_header] + tracks) + '\n')
    if fins is None:
        fins = ['0.0,0,1.5,0,0,0']
    fp.write_text('\n'.join([FINS] + fins) + '\n')
    return tp, fp


def refused(tmp_path, tracks, fins=None, extra=(), tracks_header=TRACKS):
    tp, fp = write_inputs(tmp_path, tracks, fins, tracks_header)
    r = shoal_fit('--tracks', tp, '--fins', fp, '--scenario', SCENARIO, '--out',
                  tmp_path / 'out', *extra, timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    assert 'Traceback' not in r.stderr, r.stderr
    assert not (tmp_path / 'out').exists()
    return r.stderr


def test_times_out_of_order_are_refused_with_the_line(tmp_path):
    rows = track_rows()
    rows[10], rows[11] = rows[11], rows[10]
    err = refused(tmp_path, rows)
    # Line 1 is the header: row k is line k + 2.
    assert 'tracks.csv:13:' in err and 'increase' in err


def test_a_robot_with_tracks_but_no_fins_is_refused(tmp_path):
    err = refused(tmp_path, track_rows(), fins=['0.0,1,1.5,0,0,0'])
    assert 'fins.csv' in err and 'no fin commands for robot 0' in err and 'line 2' in err


def test_nan_is_refused_with_the_line(tmp_path):
    rows = track_rows()
    rows[5] = rows[5].replace(rows[5].split(',')[2], 'nan')
    err = refused(tmp_path, rows)
    assert 'tracks.csv:7:' in err and 'x_m' in err


def test_nan_in_the_fins_is_refused_with_the_line(tmp_path):
    err = refused(tmp_path, track_rows(), fins=['0.0,0,1.5,0,0,0', '5.0,0,nan,0,0,0'])
    assert 'fins.csv:3:' in err and 'caudal_hz' in err


def test_fins_out_of_order_are_refused_with_the_line(tmp_path):
    err = refused(tmp_path, track_rows(), fins=['0.0,0,1.5,0,0,0', '5.0,0,0,0,0,0',
                                                 '4.0,0,1.5,0,0,0'])
    assert 'fins.csv:4' in err and 'time order' in err


def test_a_gap_longer_than_a_segment_is_refused(tmp_path):
    rows = track_rows(n=800, speed=0.04, x0=-2.0)
    rows = rows[:200] + rows[500:]   # 30 s without samples: longer than a 25 s segment
    err = refused(tmp_path, rows)
    assert 'tracks.csv:202:' in err and 'gap' in err and 'line 201' in err


def test_positions_in_millimetres_are_refused(tmp_path):
    rows = []
    for r in track_rows():
        f = r.split(',')
        f[2], f[3] = '%.2f' % (1000 * float(f[2])), '%.2f' % (1000 * float(f[3]))
        rows.append(','.join(f))
    err = refused(tmp_path, rows)
    assert 'tracks.csv:' in err and 'millimetres' in err


def test_missing_columns_are_refused(tmp_path):
    rows = [','.join(r.split(',')[:3]) for r in track_rows()]
    err = refused(tmp_path, rows, tracks_header='t_s,robot,x_m')
    assert 'tracks.csv:1:' in err and 'missing column y_m' in err


def test_an_unknown_fit_path_names_the_valid_ones(tmp_path):
    err = refused(tmp_path, track_rows(), extra=('--fit', 'robot.drag.surge_cd'))
    assert 'robot.drag.surge_cd is not a parameter' in err
    assert 'robot.drag.surge_cd_forward' in err and 'robot.body.net_buoyancy_n' in err


def test_an_unknown_robot_is_refused(tmp_path):
    err = refused(tmp_path, track_rows(), extra=('--robot', '3'))
    assert 'tracks.csv' in err and 'no robot 3' in err and 'robots in them: 0' in err


# -- recovery on synthetic ground truth ---------------------------------------------------------

# The issue's tolerances: relative for forces and drag, absolute (N) for the net buoyancy.
RELATIVE = {
    'robot.fins.caudal.max_force_n': 0.05,
    'robot.fins.pectoral_left.max_force_n': 0.05,
    'robot.fins.pectoral_right.max_force_n': 0.05,
    'robot.fins.dorsal.max_force_n': 0.05,
    'robot.drag.surge_cd_forward': 0.05,
    'robot.drag.sway_cd': 0.05,
    'robot.drag.heave_cd': 0.10,
    'robot.drag.yaw_cd': 0.10,
}
ABSOLUTE = {'robot.body.net_buoyancy_n': 0.3e-3}


@pytest.fixture(scope='module')
def fits(tmp_path_factory):
    """seed -> (synthetic run, fit.json, output directory, shoal-fit's stdout)."""
    import shoal.fit.synthetic as syn
    out = {}
    for seed in SEEDS:
        d = tmp_path_factory.mktemp('seed%d' % seed)
        run = syn.make(str(d / 'data'), seed)
        r = shoal_fit('--tracks', run['tracks'], '--fins', run['fins'], '--scenario',
                      run['scenario'], '--out', d / 'fit', '--jobs', 2, '--no-plots')
        assert r.returncode == 0, r.stdout + r.stderr
        with open(d / 'fit' / 'fit.json') as f:
            out[seed] = (run, json.load(f), d / 'fit', r.stdout)
    return out


def recovery_rows(fits, seed):
    """(path, true, fitted, lo, hi) of every default parameter, each asserted determined."""
    run, fit, _, stdout = fits[seed]
    rows = []
    for path, true in run['true'].items():
        e = fit['parameters'][path]
        assert e['determined'], (path, e, stdout)
        rows.append((path, true, e['value']) + tuple(e['ci95']))
    return rows


@pytest.mark.parametrize('seed', SEEDS)
def test_recovers_every_default_parameter_within_the_issues_tolerance(fits, seed):
    for path, true, value, lo, hi in recovery_rows(fits, seed):
        row = '%s: true %.6g fitted %.6g [%.6g, %.6g]' % (path, true, value, lo, hi)
        if path in ABSOLUTE:
            assert abs(value - true) <= ABSOLUTE[path], row
        else:
            assert abs(value / true - 1) <= RELATIVE[path], row
        # Within 3 standard errors (1.53 times the 95 % half-width): a wider miss is a bias.
        assert abs(value - true) <= 3.0 / 1.96 * 0.5 * (hi - lo), row


def test_the_95_percent_intervals_cover_the_truth_as_often_as_95_percent_intervals_do(fits):
    """Honest 95 % intervals miss one time in 20: over the 9 parameters of 5 seeds about 2 of
    45, and all 45 cover only one time in 10. Too narrow intervals would miss more often than
    5 % plus two binomial standard deviations of the count (for seed 1 alone: 1 of 9)."""
    rows = [(seed,) + r for seed in SEEDS for r in recovery_rows(fits, seed)]
    misses = [r for r in rows if not r[4] <= r[2] <= r[5]]
    n = len(rows)
    allowed = int(0.05 * n + 2 * math.sqrt(0.05 * 0.95 * n))
    print('\n| seed | parameter | true | fitted | error | 95 % interval |\n|---|---|---:|---:|---:|---|')
    for seed, path, true, value, lo, hi in rows:
        print('| %d | `%s` | %.6g | %.6g | %+.2f %% | [%.6g, %.6g] |' % (
            seed, path, true, value, 100 * (value / true - 1), lo, hi))
    print('95 %% intervals missing the truth: %d of %d%s' % (len(misses), n, ''.join(
        '\n  seed %d %s: true %.6g fitted %.6g [%.6g, %.6g]' % m for m in misses)))
    assert len(misses) <= allowed, misses


@pytest.mark.parametrize('seed', SEEDS)
def test_the_fitted_model_tracks_within_the_noise(fits, seed):
    _, fit, _, _ = fits[seed]
    # 5 mm on x and y: the horizontal error's RMS is 5 mm * sqrt(2) when the model is right.
    assert fit['rms_position_m'] < 0.0085
    assert fit['rms_position_before_m'] > 2 * fit['rms_position_m']


def test_the_profile_is_a_robot_overlay_shoal_sim_runs(fits, tmp_path):
    _, fit, out, _ = fits[SEEDS[0]]
    with open(out / 'profile.yaml') as f:
        profile = yaml.safe_load(f)
    for path, e in fit['parameters'].items():
        node = profile
        for k in path.split('.'):
            node = node[k]
        assert node == pytest.approx(e['value'], rel=1e-6)
    r = subprocess.run([os.path.join(BIN, 'shoal-sim'), '--scenario', SCENARIO, '--in-process',
                        '--duration', '2', '--profile', str(out / 'profile.yaml')],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr


def test_predicts_a_held_out_manoeuvre_within_2_cm(fits, tmp_path):
    """The fitted profile against the same robot (the same seed's model) in a manoeuvre the
    fit never saw, from the true start, over 30 s."""
    import shoal.fit.synthetic as syn
    import shoal.log
    import shoal.sim
    holdout = syn.holdout_scenario()
    if not os.path.exists(holdout):
        pytest.skip('no %s' % holdout)
    seed = SEEDS[0]
    run, _, out, _ = fits[seed]
    ho = syn.make(str(tmp_path / 'holdout'), seed, scenario=holdout)
    assert ho['true'] == pytest.approx(run['true'])
    log = shoal.log.read(ho['sim_log'])
    tr, fn = log.truth[log.truth.robot == 0], log.fins[log.fins.robot == 0]
    fins = np.stack([fn.caudal_hz, fn.pectoral_left_hz, fn.pectoral_right_hz, fn.dorsal_hz],
                    axis=1)
    replay = shoal.sim.Replay(holdout, profile=str(out / 'profile.yaml'))
    errors = []
    t = np.asarray(tr.time_s)
    for t0 in np.arange(t[0], t[-1] - 30.0 + 1e-9, 30.0):
        k = int(np.searchsorted(t, t0))
        start = [tr.x_m[k], tr.y_m[k], tr.z_m[k], tr.yaw_rad[k], tr.vx_mps[k], tr.vy_mps[k],
                 tr.vz_mps[k], tr.yaw_rate_rps[k]]
        sel = (t > t[k]) & (t <= t[k] + 30.0)
        sim = replay.run(0, start, t[k], np.asarray(fn.time_s), fins, t[sel])
        d = sim[:, :3] - np.stack([tr.x_m[sel], tr.y_m[sel], tr.z_m[sel]], axis=1)
        rms = math.sqrt(np.mean(np.sum(d * d, axis=1)))
        errors.append((t0, rms))
    assert errors
    print('held-out RMS position error over 30 s: %s' % ', '.join(
        '%.1f mm from %.0f s' % (1e3 * e, t0) for t0, e in errors))
    assert max(e for _, e in errors) < 0.02


def test_mass_with_forces_and_drag_is_reported_not_determined(tmp_path):
    """Scaling mass, yaw inertia, forces, drag and buoyancy together changes no trajectory: the
    fit must say so, not return numbers. The first 300 s (dives, straight runs, the first spot
    turns) suffice to show it."""
    import shoal.fit.synthetic as syn
    from shoal.fit.params import DEFAULT_PARAMETERS, MASS_PARAMETERS
    run = syn.make(str(tmp_path / 'data'), 2, duration_s=300)
    paths = list(DEFAULT_PARAMETERS) + list(MASS_PARAMETERS)
    r = shoal_fit('--tracks', run['tracks'], '--fins', run['fins'], '--scenario', SCENARIO,
                  '--out', tmp_path / 'fit', '--jobs', 2, '--no-plots', '--fit', ','.join(paths))
    assert r.returncode == 0, r.stdout + r.stderr
    with open(tmp_path / 'fit' / 'fit.json') as f:
        fit = json.load(f)
    for path in MASS_PARAMETERS + ('robot.fins.caudal.max_force_n', 'robot.drag.surge_cd_forward',
                                   'robot.body.net_buoyancy_n'):
        e = fit['parameters'][path]
        assert e['determined'] is False and e['value'] is None and e['ci95'] is None, (path, e)
        assert 'leaves every trajectory unchanged' in e['reason'] or 'correlated' in e['reason']
    with open(tmp_path / 'fit' / 'profile.yaml') as f:
        text = f.read()
    assert 'effective_mass_kg: 0.5   # NOT DETERMINED' in text
    with open(tmp_path / 'fit' / 'report.md') as f:
        assert 'Weigh the robot' in f.read()


def test_fins_and_depths_from_the_robots_log(tmp_path):
    """--fins LOG: the commands from SHOAL_R0_FINS and, with no z_m in the tracks, the depths
    from SHOAL_R0_DEPTH. The first 100 s of the manoeuvres are dives and rises: with the dorsal
    force given, they determine the heave drag and the net buoyancy."""
    import shoal.fit.synthetic as syn
    run = syn.make(str(tmp_path / 'data'), 4, duration_s=100)
    tracks = tmp_path / 'xy.csv'
    with open(run['tracks']) as f, open(tracks, 'w') as g:
        for line in f:
            g.write(','.join(line.rstrip('\n').split(',')[:4]) + '\n')
    paths = ['robot.drag.heave_cd', 'robot.body.net_buoyancy_n']
    dorsal = 'robot.fins.dorsal.max_force_n'
    r = shoal_fit('--tracks', tracks, '--fins', run['log'], '--scenario', SCENARIO, '--out',
                  tmp_path / 'fit', '--jobs', 2, '--no-plots', '--fit', ','.join(paths),
                  '--set', '%s=%r' % (dorsal, run['true'][dorsal]))
    assert r.returncode == 0, r.stdout + r.stderr
    with open(tmp_path / 'fit' / 'fit.json') as f:
        fit = json.load(f)
    for p in paths:
        e = fit['parameters'][p]
        assert e['determined'], (p, e)
        assert abs(e['value'] / run['true'][p] - 1) < 0.05, (p, e, run['true'][p])
    assert fit['rms_depth_m'] < 0.0065


def test_tracks_and_fins_on_the_unix_clock_fit_as_from_zero(tmp_path):
    """A robot stamps its fin commands with its wall clock (microseconds since 1970), and an
    overhead tracker synchronised to it (chrony) stamps its tracks so: times near 1.8e9 s give
    the fit of the same run stamped from 0, and tracks on another clock are refused."""
    import shoal.fit.synthetic as syn
    run = syn.make(str(tmp_path / 'data'), 4, duration_s=100)
    offset = 1766570000.0
    shifted = {}
    for name in ('tracks', 'fins'):
        with open(run[name]) as f:
            lines = f.read().splitlines()
        rows = ['%.3f,%s' % (float(l.split(',', 1)[0]) + offset, l.split(',', 1)[1])
                for l in lines[1:]]
        shifted[name] = tmp_path / ('%s_unix.csv' % name)
        shifted[name].write_text('\n'.join([lines[0]] + rows) + '\n')
    dorsal = 'robot.fins.dorsal.max_force_n'
    common = ('--scenario', SCENARIO, '--jobs', 2, '--no-plots', '--fit',
              'robot.drag.heave_cd,robot.body.net_buoyancy_n',
              '--set', '%s=%r' % (dorsal, run['true'][dorsal]))
    values = []
    for tracks, fins, out in ((run['tracks'], run['fins'], 'zero'),
                              (shifted['tracks'], shifted['fins'], 'unix')):
        r = shoal_fit('--tracks', tracks, '--fins', fins, '--out', tmp_path / out, *common)
        assert r.returncode == 0, r.stdout + r.stderr
        with open(tmp_path / out / 'fit.json') as f:
            fit = json.load(f)
        values.append({p: e['value'] for p, e in fit['parameters'].items()})
    for p in values[0]:
        assert values[1][p] == pytest.approx(values[0][p], rel=1e-6), p
    r = shoal_fit('--tracks', run['tracks'], '--fins', shifted['fins'], '--out',
                  tmp_path / 'mixed', *common)
    assert r.returncode == 2 and 'one clock' in r.stderr, r.stdout + r.stderr
