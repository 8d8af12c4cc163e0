"""shoal.fit.synthetic: the calibration run from a perturbed robot model, tracked as a lab would
track it. Its files have the issue's formats; the noise has the stated standard deviation
against the ground truth; the perturbations are 10-40 %, seeded, the two pectorals apart; the
robot keeps clear of the tank's wall, floor and surface; the fins CSV is the log's commands, and
they replay to the logged truth; and the manoeuvres determine every default parameter (the
Fisher information of the sampled positions, as shoal-fit's 25 s segments see them). About 40 s.
"""
import csv
import math
import os
import subprocess
import sys

import lcm
import numpy as np
import pytest

import shoal.log
import shoal.sim
import shoal.fit.synthetic as syn
from shoal.fit.params import DEFAULT_PARAMETERS

SOURCE = os.environ.get('SHOAL_SOURCE_DIR', os.getcwd())
SCENARIO = os.path.join(SOURCE, 'config', 'scenarios', 'calibration.yaml')
HOLDOUT = os.path.join(SOURCE, 'config', 'scenarios', 'calibration_holdout.yaml')
TANK_RADIUS_M, TANK_DEPTH_M = 3.2, 2.4
HULL_REACH_M = 0.125   # the hull's front, ahead of LED1
HULL_HEIGHT_M = 0.08   # below LED1
CLEARANCE_M = 0.2


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp('syn')
    return syn.make(str(d), 3, scenario=SCENARIO)


def read_csv(path):
    with open(path, newline='') as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def truth(run):
    log = shoal.log.read(run['sim_log'])
    return log.truth[log.truth.robot == 0]


def test_the_files_have_the_issues_formats(run):
    header, rows = read_csv(run['tracks'])
    assert header == ['t_s', 'robot', 'x_m', 'y_m', 'z_m', 'yaw_rad']
    t = np.array([float(r[0]) for r in rows])
    assert np.allclose(np.diff(t), 0.1)                     # positions at 10 Hz
    assert t[-1] == pytest.approx(595.0)
    assert all(r[1] == '0' and r[2] and r[3] and r[5] == '' for r in rows)   # no yaw
    with_z = np.array([r[4] != '' for r in rows])
    assert with_z[::2].all() and not with_z[1::2].any()     # depth at 5 Hz, empty between
    header, rows = read_csv(run['fins'])
    assert header == ['t_s', 'robot', 'caudal_hz', 'pectoral_left_hz', 'pectoral_right_hz',
                      'dorsal_hz']
    assert len(rows) > 5000 and all(len(r) == 6 for r in rows)
    channels = {e.channel for e in lcm.EventLog(run['log'], 'r')}
    assert channels == {'SHOAL_R0_FINS', 'SHOAL_R0_DEPTH'}   # a robot's bus: no ground truth
    assert set(run['true']) == set(run['start']) == set(DEFAULT_PARAMETERS)
    assert run['scenario'] == os.path.abspath(SCENARIO)


def test_the_noise_has_the_stated_standard_deviation(run):
    tr = truth(run)
    at = {t: i for i, t in enumerate(tr.time_s)}
    _, rows = read_csv(run['tracks'])
    i = np.array([at[float(r[0])] for r in rows])
    dx = np.array([float(r[2]) for r in rows]) - tr.x_m[i]
    dy = np.array([float(r[3]) for r in rows]) - tr.y_m[i]
    zr = [(k, float(r[4])) for k, r in zip(i, rows) if r[4]]
    dz = np.array([z for _, z in zr]) - tr.z_m[[k for k, _ in zr]]
    # n samples: the sample standard deviation is within 3 / sqrt(2 n) of the true one
    for d, sd in ((dx, 0.005), (dy, 0.005), (dz, 0.005)):
        n = len(d)
        assert abs(np.std(d) / sd - 1) < 3 / math.sqrt(2 * n), (np.std(d), n)
        assert abs(np.mean(d)) < 3 * sd / math.sqrt(n)
    assert abs(np.corrcoef(dx, dy)[0, 1]) < 3 / math.sqrt(len(dx))


def test_perturbations_are_10_to_40_percent_seeded_and_the_pectorals_differ():
    start = syn.default_values(SCENARIO)
    assert start['robot.fins.caudal.max_force_n'] == pytest.approx(0.020)
    assert start['robot.body.net_buoyancy_n'] == pytest.approx(0.001)
    signs = []
    for seed in range(100):
        v = syn.perturbed_values(seed, start)
        assert v == syn.perturbed_values(seed, start)
        f = np.array([v[p] / start[p] - 1 for p in start])
        assert np.all((np.abs(f) >= 0.1 - 1e-12) & (np.abs(f) <= 0.4 + 1e-12)), (seed, f)
        left, right = (v['robot.fins.%s.max_force_n' % s] for s in ('pectoral_left',
                                                                      'pectoral_right'))
        assert abs(left - right) >= 0.05 * start['robot.fins.pectoral_left.max_force_n']
        signs.append(np.sign(f))
    signs = np.array(signs)
    assert 0.35 < np.mean(signs > 0) < 0.65                 # random sign, both ways
    assert syn.perturbed_values(1, start) != syn.perturbed_values(2, start)
    with pytest.raises(ValueError):
        syn.perturbed_values(0, start, (0.3, 0.2))


def test_the_same_seed_writes_the_same_files(run, tmp_path):
    again = syn.make(str(tmp_path), 3, scenario=SCENARIO)
    assert again['true'] == run['true']
    for key in ('tracks', 'fins'):
        with open(run[key], 'rb') as a, open(again[key], 'rb') as b:
            assert a.read() == b.read(), key
    other = syn.make(str(tmp_path / 'other'), 4, scenario=SCENARIO, duration_s=10)
    assert other['true'] != run['true']


def test_the_fins_csv_is_the_logs_commands_and_replays_to_the_truth(run):
    _, rows = read_csv(run['fins'])
    csv_t = np.array([float(r[0]) for r in rows])
    csv_hz = np.array([[float(x) for x in r[2:]] for r in rows])
    for path in (run['log'], run['sim_log']):
        f = shoal.log.read(path).fins
        assert np.array_equal(csv_t, f.time_s)
        assert np.array_equal(csv_hz, np.stack([f.caudal_hz, f.pectoral_left_hz,
                                                f.pectoral_right_hz, f.dorsal_hz], axis=1))
    # shoal-fit's model of the run: those commands, in the true model, from the true start.
    tr = truth(run)
    replay = shoal.sim.Replay(run['scenario'], set=syn._sets(run['true']))
    start = [tr.x_m[0], tr.y_m[0], tr.z_m[0], tr.yaw_rad[0], 0, 0, 0, 0]
    sim = replay.run(0, start, 0.0, csv_t, csv_hz, np.asarray(tr.time_s))
    assert np.array_equal(sim[:, :3], np.stack([tr.x_m, tr.y_m, tr.z_m], axis=1))


@pytest.mark.parametrize('scenario', [SCENARIO, HOLDOUT])
def test_the_robot_keeps_clear_of_the_wall_the_floor_and_the_surface(scenario, tmp_path):
    for seed in range(10):
        d = syn.make(str(tmp_path / str(seed)), seed, scenario=scenario)
        tr = truth(d)
        r = np.hypot(tr.x_m, tr.y_m) + HULL_REACH_M
        assert r.max() <= TANK_RADIUS_M - CLEARANCE_M, (seed, r.max())
        dived = tr.time_s >= (50.0 if scenario == SCENARIO else 20.0)   # from the surface down
        assert tr.z_m[dived].min() >= CLEARANCE_M, (seed, tr.z_m[dived].min())
        assert tr.z_m.max() + HULL_HEIGHT_M <= TANK_DEPTH_M - CLEARANCE_M, (seed, tr.z_m.max())


def test_the_held_out_run_is_the_same_robot(tmp_path):
    a = syn.make(str(tmp_path / 'a'), 5, scenario=HOLDOUT)
    b = syn.make(str(tmp_path / 'b'), 5, scenario=SCENARIO, duration_s=5)
    assert a['true'] == b['true']
    _, rows = read_csv(a['tracks'])
    assert float(rows[-1][0]) == pytest.approx(40.0)


def test_rates_that_do_not_fit_the_clock_are_refused(tmp_path):
    with pytest.raises(ValueError, match='depth_hz'):
        syn.make(str(tmp_path), 0, scenario=SCENARIO, depth_hz=3, duration_s=5)
    d = syn.make(str(tmp_path / 'fast'), 0, scenario=SCENARIO, pos_hz=20, depth_hz=10,
                 duration_s=5)
    _, rows = read_csv(d['tracks'])
    t = np.array([float(r[0]) for r in rows])
    assert np.allclose(np.diff(t), 0.05) and all(r[4] for r in rows[::2])


def test_every_default_parameter_is_determined_and_none_two_are_collinear():
    """The manoeuvres' Fisher information at the model's values, the starts of shoal-fit's 25 s
    segments fitted alongside: each parameter's 95 % half-interval half the issue's tolerance
    or less, no correlation of 0.95 or more."""
    r = syn.identifiability(SCENARIO, segment_s=25.0)
    print(syn.format_identifiability(r))
    sd = dict(zip(r['paths'], r['sd']))
    value = dict(zip(r['paths'], r['values']))
    for path in r['paths']:
        if path == 'robot.body.net_buoyancy_n':
            assert 1.96 * sd[path] * value[path] < 0.3e-3 / 2, path
        else:
            tol = 0.10 if path in ('robot.drag.heave_cd', 'robot.drag.yaw_cd') else 0.05
            assert 1.96 * sd[path] < tol / 2, (path, sd[path])
    corr = np.abs(np.array(r['correlation']) - np.eye(len(r['paths'])))
    assert corr.max() < 0.95
    assert r['condition'] < 30


def test_the_command_line_writes_the_files(tmp_path):
    r = subprocess.run([sys.executable, '-m', 'shoal.fit.synthetic', str(tmp_path), '--seed', '2',
                        '--duration', '20'], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert 'robot.drag.sway_cd' in r.stdout
    for name in ('tracks.csv', 'fins.csv', 'fins.lcmlog', 'sim.lcmlog', 'synthetic.json'):
        assert (tmp_path / name).exists(), name
    bad = subprocess.run([sys.executable, '-m', 'shoal.fit.synthetic', str(tmp_path / 'x'),
                          '--scenario', str(tmp_path / 'none.yaml')],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 1 and 'none.yaml' in bad.stderr and 'Traceback' not in bad.stderr
