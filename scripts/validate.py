#!/usr/bin/python3
"""Validates shoal against the authors' simulator (FastSim) on the paper's section 5
experiments, and runs the section 4 hardware scenarios: writes docs/VALIDATION.md and
docs/validation/*.png (generated; never edit them by hand).

  scripts/validate.py [--bin DIR] [--trials 30] [--hexagon-trials 60] [--hexagon-more-trials 60]
                      [--hexagon-rendered-trials 10] [-j N] [--experiments A,B,...]
                      [--duration 500] [--out docs] [--check]

Columns: (a) the reference data in test/validation/reference/ (scripts/reference_data.py),
(b) shoal --profile reference --perception analytic (skipped, with a note, while shoal-sim
does not list --profile), (c) shoal as shipped, analytic, (d) shoal as shipped, rendered,
(m) shoal's physics and vision with the paper's law (--profile paper_law), analytic; then
ablations: of the shipped law's rules (e-l) and of the world (n, o: the shipped law and the
paper's law in shoal's physics without sideslip, as the authors' simulator integrates).
Trial i is --seed i. Every run's log is reduced with shoal.validation.formation
(src/python/shoal/validation/formation.py, from the build tree's package: PYTHONPATH=BUILD/python,
else build/python; the same code that reduced the reference) and deleted. --check evaluates
bounds meant for ctest's reduced run and exits 1 if one fails: on the 5.1 experiments, column (b)
against the reference data (the report's (b) vs (a) targets, the mean's bound widened by three
standard errors for the few trials), shoal's tanh followers end within 0.4 m of their slot,
formation.py and shoal-log metrics agree, and the reference files agree with themselves.
"""
import argparse
import collections
import datetime
import io
import json
import math
import multiprocessing
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# shoal.validation from the build tree's package: PYTHONPATH (make validate sets it), else
# build/python.
sys.path.append(os.path.join(ROOT, 'build', 'python'))
from shoal.validation import formation  # noqa: E402

import matplotlib  # noqa: E402
matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
from PIL import Image  # noqa: E402  (matplotlib's own dependency)

SECTION5 = ['5_1_outside_zones', '5_1_inside_zones', '5_1_outside_tanh', '5_1_inside_tanh',
            '5_2_hexagon', '5_2_two_leaders']
HARDWARE = ['4_1_side_by_side', '4_2_circle_inside', '4_2_circle_outside', '4_3_two_followers']
COLUMNS = collections.OrderedDict([
    ('a', 'reference (FastSim)'),
    ('b', 'shoal --profile reference, analytic'),
    ('c', 'shoal shipped, analytic'),
    ('d', 'shoal shipped, rendered'),
    ('m', "shoal's physics with the paper's law (`--profile paper_law`), analytic"),
    ('e', 'shipped, analytic, steering.damping_s 0 (the paper steers on the bearing alone)'),
    ('f', 'shipped, analytic, avoid.radius_m 0 (the paper has no avoid rule)'),
    ('g', "shipped, analytic, vision.smoothing_alpha 0.3 (the robots' distance EMA)"),
    ('h', 'shipped, rendered, avoid.front_m 0 and lost.distance_invalid bearing (the paper)'),
    ('i', 'shipped, rendered, lost.heading_invalid assume_away (no use of the heading guess)'),
    ('j', 'shipped, rendered, avoid.slot_frac 0 and avoid.escape_frac 0 (the 0.15 m circle only)'),
    ('k', 'shipped, rendered, vision.lone_blob ignore and vision.pair_min_area_frac 0 (one blob '
          'is no leader; any two blobs may pair)'),
    ('l', "shipped, rendered, lost.heading_resolve none (the vision's heading guess as it is, "
          'never its mirror)'),
    ('n', "shipped, analytic, sim.physics.sideslip false (the authors' simulator's kinematics: "
          'the velocity turns with the body, no sideslip in a turn)'),
    ('o', "the paper's law (`--profile paper_law`), analytic, sim.physics.sideslip false"),
])
# Each default of shoal's that goes beyond the paper's law, switched back to the paper's rule
# one at a time on the shipped analytic runs: the default stays only where it does as well.
ABLATIONS = {
    'e': ['followers.*.controller.steering.damping_s=0'],
    'f': ['followers.*.controller.avoid.radius_m=0'],
    'g': ['vision.smoothing_alpha=0.3'],
    'h': ['followers.*.controller.avoid.front_m=0',
          'followers.*.controller.lost.distance_invalid=bearing'],
    'i': ['followers.*.controller.lost.heading_invalid=assume_away'],
    'j': ['followers.*.controller.avoid.slot_frac=0', 'followers.*.controller.avoid.escape_frac=0'],
    'k': ['vision.lone_blob=ignore', 'vision.pair_min_area_frac=0'],
    'l': ['followers.*.controller.lost.heading_resolve=none'],
    # Not the law but the world: the one term of the authors' simulator's physics that moves
    # the 5.1 zones followers (the body turning about LED1 or robots passing through each other
    # move the inside follower less, each alone).
    'n': ['sim.physics.sideslip=false'],
    'o': ['sim.physics.sideslip=false'],
}
# Columns run on some experiments only (the world ablations: the 5.1 zones comparison).
ONLY = {'n': tuple(SECTION5[:4]), 'o': tuple(SECTION5[:4])}
RENDERED_COLUMNS = ('d', 'h', 'i', 'j', 'k', 'l')
# Columns run with a profile, by name.
PROFILES = {'b': 'reference', 'm': 'paper_law', 'o': 'paper_law'}
# The reference's two-leader experiment turns right at once when it sees no leader (caudal 0.1,
# left pectoral 0.1, the dorsal as it was) where its other experiments keep the last commands.
# It fixes only the first leader's heading (+x): the second keeps the heading drawn at random
# for every robot, so the two circles overlap differently in every trial (with +x for both, as
# the scenario has it, they only touch, and the followers kept farther from their leader: 861
# and 1145 mm from the left- and right-turning one against the reference's 780 and 954 mm; drawn
# at random, 787 and 928 mm, 30 trials).
REFERENCE_SETS = {
    '5_2_two_leaders': ['followers.*.controller.lost={hold_s: 0, search: turn, search_side: right, '
                        'search_caudal_hz: 0.3, search_pectoral_hz: 1.0, search_dorsal: hold}',
                        'leaders.1.start.random_yaw=true'],
}
TRAJ_TRIALS = 3
DPI = 80

# What the paper reports for its hardware runs (section 4), quoted with the figure it is from.
PAPER_HARDWARE = {
    '4_1_side_by_side': {
        'text': 'Sec. 4.1, Fig. 3e-f: "the follower kept about 250 mm from the leader in the '
                'follow zone"; it descended to the leader\'s plane in 0-14 s, then oscillated '
                'about its depth with a maximum deviation of about 140 mm (1.06 BL).',
        'dist_leader_m': 0.250, 'depth_dev_max_m': 0.140},
    '4_2_circle_outside': {
        'text': 'Sec. 4.2, Fig. 4c: following on the outside, "the distance to the leader '
                'averaged around 350 mm, which was ~1 BL larger than the intended following '
                'distance" (196-212 mm); a lagged, staggered formation.',
        'dist_leader_m': 0.350},
    '4_2_circle_inside': {
        'text': 'Sec. 4.2, Fig. 4c: following on the inside, "the average following distance '
                '... was approximately 0.5 BL less than the target" (about 140 mm against '
                '196-212 mm); overshoot in the leader\'s turns, an erratic path.',
        'dist_leader_m': 0.204 - 0.065},
    '4_3_two_followers': {
        'text': 'Sec. 4.3, Fig. 5: the followers "initially started in the wrong position" and '
                '"quickly achieve the correct side by side formation" (frames t = 0 to 36 s), '
                'holding it through an unexpected turn of the leader.',
        'dist_leader_m': None},
}


# ---------------------------------------------------------------------------------------------
# Running shoal

def scenario_path(name):
    return os.path.join(ROOT, 'config', 'scenarios', name + '.yaml')


def sim_help(bin_dir):
    r = subprocess.run([os.path.join(bin_dir, 'shoal-sim'), '--help'], capture_output=True,
                       text=True)
    return r.stdout + r.stderr


def wait_for_binaries(bin_dir, timeout_s=600):
    """Another engineer may be relinking build/bin: wait until both tools are executable."""
    t0 = time.time()
    while not all(os.access(os.path.join(bin_dir, e), os.X_OK) for e in ('shoal-sim', 'shoal-log')):
        if time.time() - t0 > timeout_s:
            raise RuntimeError('shoal-sim or shoal-log not executable in %s for %d s'
                               % (bin_dir, timeout_s))
        time.sleep(5)


def run_shoal(job):
    """One shoal run, reduced: formation metrics, shoal-log metrics (cross-check), distance
    series at 1 s, trajectories at 1 s when asked. The log is deleted afterwards."""
    d = tempfile.mkdtemp(prefix='run-', dir=job['work'])
    log = os.path.join(d, 'run.lcmlog')
    cmd = [os.path.join(job['bin'], 'shoal-sim'), '--scenario', job['scenario'],
           '--in-process', '--seed', str(job['seed'])]
    if job.get('duration'):
        cmd += ['--duration', str(job['duration'])]
    if job.get('profile'):
        cmd += ['--profile', job['profile']]
    for a in job.get('sets', []):
        cmd += ['--set', a]
    cmd += ['--perception', job['perception'], '--log', log, '--quiet']
    out = dict(job, command=' '.join(shlex.quote(c) for c in cmd))
    try:
        wait_for_binaries(job['bin'])
        t0 = time.time()
        r = subprocess.run(cmd, capture_output=True, text=True)
        out['wall_s'] = time.time() - t0
        if r.returncode != 0:
            out['error'] = 'shoal-sim exit %d: %s' % (r.returncode, r.stderr.strip()[-400:])
            return out
        shoal_log = os.path.join(job['bin'], 'shoal-log')
        wait_for_binaries(job['bin'])
        subprocess.run([shoal_log, 'csv', log, '-o', d], check=True, capture_output=True)
        traj = formation.load_truth_csv(os.path.join(d, 'truth.csv'))
        duration = traj.t[-1]
        steady, conv = formation.default_windows(job.get('duration') or round(duration))
        r = subprocess.run([shoal_log, 'metrics', log, '--json', '--from', str(steady),
                            '--threshold', str(formation.SLOT_THRESHOLD_M),
                            '--converge-by', str(conv)],
                           capture_output=True, text=True)
        shoal_metrics = json.loads(r.stdout)
        leaders = [i for i in traj.ids if traj.leds_on[i]]
        followers = [(f['id'], math.radians(f['slot_alpha_deg']), f['slot_lateral_m'])
                     for f in shoal_metrics['followers']]
        m = formation.run_metrics(traj, leaders, followers, steady, conv)
        m['turn'] = {str(l): formation.turn_direction(traj, l) for l in leaders}
        m['shoal_log'] = {str(f['id']): {k: f.get(k) for k in (
            'leader_id', 'dist_leader_mean_m', 'dist_leader_std_m', 'dist_slot_mean_m',
            'converge_time_s', 'converged', 'collisions', 'depth_offset_mean_m')}
            for f in shoal_metrics['followers']}
        m['shoal_collisions'] = sum(f.get('collisions', 0) for f in shoal_metrics['followers'])
        m['sim_wall_s'] = shoal_metrics.get('wall_time_s')
        m['version'] = shoal_metrics.get('version')
        m['depth_offset'] = {str(f['id']): formation.depth_offset(traj, f['id'], f['leader_id'],
                                                                  steady)
                             for f in m['followers']}
        out['metrics'] = m
        out['dist'] = {}
        for f in m['followers']:
            ts, dd = formation.distance_series(traj, f['id'], f['leader_id'])
            out['dist'][f['id']] = np.round(dd * 1000).astype(int)
        if job.get('traj'):
            rs = formation.resample(traj)
            out['traj'] = (rs.t, rs.xyz, rs.yaw)
        return out
    except Exception as e:  # reported in the report, not fatal for the other runs
        out['error'] = '%s: %s' % (type(e).__name__, e)
        return out
    finally:
        if not job.get('keep_logs'):
            shutil.rmtree(d, ignore_errors=True)


def leader_only_scenario(name, work):
    """The scenario with its followers removed, to measure the leader's open-loop circle."""
    src = open(scenario_path(name)).read()
    base = os.path.dirname(scenario_path(name))
    src = re.sub(r'^(robot_model:\s*)(\S+)',
                 lambda m: m.group(1) + os.path.normpath(os.path.join(base, m.group(2))),
                 src, flags=re.M)
    src = src[:src.index('\nfollowers:')] + '\nfollowers: []\n'
    path = os.path.join(work, name + '_leader_only.yaml')
    open(path, 'w').write(src)
    return path


# ---------------------------------------------------------------------------------------------
# Reference data

def load_reference(ref_dir, name):
    path = os.path.join(ref_dir, name + '.json')
    if not os.path.exists(path):
        return None
    doc = json.load(open(path))
    dist = collections.defaultdict(dict)
    with open(os.path.join(ref_dir, name + '_distance.csv')) as f:
        next(f)
        for line in f:
            v = [int(x) for x in line.split(',')]
            dist[v[0]][v[1]] = np.array(v[3:])
    traj = {}
    data = np.loadtxt(os.path.join(ref_dir, name + '_traj.csv'), delimiter=',', skiprows=1,
                      ndmin=2)
    for trial in np.unique(data[:, 0]).astype(int):
        rows = data[data[:, 0] == trial]
        ids = np.unique(rows[:, 2]).astype(int)
        t = rows[rows[:, 2] == ids[0], 1]
        traj[trial] = (t, {i: rows[rows[:, 2] == i, 3:6] for i in ids},
                       {i: rows[rows[:, 2] == i, 6] for i in ids})
    leaders = [l['id'] for l in doc['experiment']['leaders']]
    runs = reference_runs(doc)
    for r in runs:
        r['dist'] = dist[r['seed']]
        r['traj'] = traj.get(r['seed'])
    return {'doc': doc, 'runs': runs, 'leaders': leaders}


def reference_runs(doc):
    """A reference data file's trials as reduced runs (as run_shoal returns them), each leader
    named by the way it turns."""
    turn = {str(l['id']): ('right' if l['turn'].startswith('right') else 'left')
            for l in doc['experiment']['leaders']}
    return [{'seed': m['trial'], 'metrics': dict(m, turn=turn)} for m in doc['trials']]


def load_more_reference(ref_dir, name):
    """The larger reference sample (REF_DIR/more/NAME.json: per-trial metrics only), or None."""
    path = os.path.join(ref_dir, 'more', name + '.json')
    if not os.path.exists(path):
        return None
    doc = json.load(open(path))
    return {'doc': doc, 'runs': reference_runs(doc)}


def check_against_reference(name, a_runs, b_runs):
    """--check: shoal's column (b) (its physics with the paper's law, `--profile reference`)
    against the reference data, as the full report's (b) vs (a) targets do, with each bound
    widened for the reduced run's few trials. Returns (problems, lines saying what was held)."""
    a, b = summarize(a_runs), summarize(b_runs)
    if a is None or b is None:
        return ['%s: (b) vs (a) not compared: column %s has no results' % (
            name, 'a' if a is None else 'b')], []
    means_a = np.array([f['dist_leader_mean_m'] for r in a_runs if 'metrics' in r
                        for f in r['metrics']['followers']])
    n_a, n_b = len(means_a), b['n_followers']
    # The reference's trial-to-trial spread stands for both samples (two trials cannot give
    # their own): the standard error of the difference of the two means.
    se = float(means_a.std(ddof=1)) * math.sqrt(1.0 / n_a + 1.0 / n_b) if n_a > 1 else 0.0
    problems, held = [], []

    def bound(what, ok, text):
        (held if ok else problems).append('%s (b) vs (a): %s: %s' % (name, what, text))

    # The report's 10 mm on the mean of trial means, plus three standard errors.
    tol = 0.010 + 3.0 * se
    bound('mean of trial means within 10 mm + 3 standard errors',
          abs(b['mean_of_means'] - a['mean_of_means']) <= tol,
          '%s vs %s (bound %s, standard error %s with %d and %d trials)' % (
              mm(b['mean_of_means']), mm(a['mean_of_means']), mm(tol), mm(se), n_b, n_a))
    # The report's max(5 mm, 50 %) on the median trial sd: a median of two is still a median
    # of the same within-trial spread, which the few trials do not widen much.
    tol = max(0.005, 0.5 * a['median_sd'])
    bound('median trial sd within max(5 mm, 50 %)',
          abs(b['median_sd'] - a['median_sd']) <= tol,
          '%s vs %s (bound %s)' % (mm(b['median_sd']), mm(a['median_sd']), mm(tol)))
    # Every follower of the reference converges in these experiments where it does in all.
    if a['converged'] == a['n_followers']:
        bound('every follower converges, as in the reference',
              b['converged'] == b['n_followers'],
              '%d/%d vs %d/%d' % (b['converged'], b['n_followers'], a['converged'],
                                  a['n_followers']))
    # The report's 20 s on the time to converge, on the mean rather than the median (a median
    # of two trials has no standard error to speak of), plus three standard errors: the random
    # starts spread it over 9-95 s in the reference's trials.
    t_a, t_b = (np.array([f['t_last_s'] for r in rs if 'metrics' in r
                          for f in r['metrics']['followers']]) for rs in (a_runs, b_runs))
    se_t = float(t_a.std(ddof=1)) * math.sqrt(1.0 / n_a + 1.0 / n_b) if n_a > 1 else 0.0
    tol = 20.0 + 3.0 * se_t
    bound('mean convergence time within 20 s + 3 standard errors',
          abs(t_b.mean() - t_a.mean()) <= tol,
          '%.1f s vs %.1f s (bound %.1f s, standard error %.1f s)' % (
              t_b.mean(), t_a.mean(), tol, se_t))
    return problems, held


def check_reference(ref, name):
    """The reference files agree with themselves: trial 0's stored metrics against a
    recomputation from its stored time series (a corrupt or mismatched file, not shoal)."""
    problems = []
    doc = ref['doc']
    m0 = doc['trials'][0]
    t, xyz, yaw = ref['runs'][0]['traj']
    traj = formation.Trajectories(t, xyz, yaw)
    f = [(x['id'], math.radians(x['alpha_deg']), x['lateral_m'])
         for x in doc['experiment']['followers']]
    re_m = formation.run_metrics(traj, ref['leaders'], f, m0['steady_from_s'],
                                 m0['converge_by_s'])
    for a, b in zip(m0['followers'], re_m['followers']):
        for key, tol in (('dist_leader_mean_m', 0.005), ('dist_slot_mean_m', 0.010)):
            if abs(a[key] - b[key]) > tol:
                problems.append('%s trial 0 follower %d: %s %.4f stored, %.4f from the 1 s '
                                'trajectories (tolerance %.3f)' % (name, a['id'], key, a[key],
                                                                   b[key], tol))
        d = ref['runs'][0]['dist'][a['id']]
        steady = np.arange(len(d)) >= m0['steady_from_s']
        mean = d[steady].mean() / 1000.0
        if abs(mean - a['dist_leader_mean_m']) > 0.003:
            problems.append('%s trial 0 follower %d: distance series mean %.4f, stored %.4f'
                            % (name, a['id'], mean, a['dist_leader_mean_m']))
    if len(doc['trials']) != doc['source']['trials']:
        problems.append('%s: %d trials stored, source says %d' % (
            name, len(doc['trials']), doc['source']['trials']))
    return problems


# ---------------------------------------------------------------------------------------------
# Summaries

def alpha_key(deg):
    return int(round(deg)) % 360


def se_mean(x):
    """Standard error of the mean of x (sample sd / sqrt(n)); None below two values."""
    x = np.asarray(x, dtype=float)
    return float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else None


def se_boot(x, stat=np.median, n=1000):
    """Bootstrap standard error of stat(x) (fixed seed: reproducible); None below two."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return None
    rng = np.random.default_rng(0)
    return float(np.std([stat(x[rng.integers(0, len(x), len(x))]) for _ in range(n)]))


def se_count(k, n):
    """Standard error of a count k of n (binomial, p estimated as k / n)."""
    p = k / n if n else 0.0
    return math.sqrt(n * p * (1.0 - p))


def summarize(runs):
    """Aggregates of a list of reduced runs (one column of one experiment)."""
    ok = [r for r in runs if 'metrics' in r]
    if not ok:
        return None
    fol = [f for r in ok for f in r['metrics']['followers']]
    means = np.array([f['dist_leader_mean_m'] for f in fol])
    sds = np.array([f['dist_leader_sd_m'] for f in fol])
    t_last = np.array([f['t_last_s'] for f in fol])
    radii = collections.defaultdict(list)
    for r in ok:
        several = len(r['metrics']['leader_radius_m']) > 1
        for lid, rad in r['metrics']['leader_radius_m'].items():
            # Several leaders are told apart by the way they turn; one is just the leader.
            radii[(lid, r['metrics']['turn'][lid]) if several else (lid,)].append(rad)
    s = {
        'n_runs': len(ok), 'n_failed': len(runs) - len(ok), 'n_followers': len(fol),
        'mean_of_means': float(means.mean()), 'median_mean': float(np.median(means)),
        'median_sd': float(np.median(sds)),
        'slot_mean': float(np.mean([f['dist_slot_mean_m'] for f in fol])),
        'converged': int(sum(f['converged'] for f in fol)),
        'runs_all_converged': int(sum(all(f['converged'] for f in r['metrics']['followers'])
                                      for r in ok)),
        't_last_median': float(np.median(t_last)), 't_last_max': float(t_last.max()),
        'episodes': int(sum(r['metrics']['contact_episodes'] for r in ok)),
        'longest_leader_contact': float(max(r['metrics']['longest_contact_with_leader_s']
                                            for r in ok)),
        'radius': {' '.join(k): float(np.median(v)) for k, v in sorted(radii.items())},
        'shoal_collisions': (int(sum(r['metrics'].get('shoal_collisions', 0) for r in ok))
                             if 'shoal_collisions' in ok[0]['metrics'] else None),
        'se_mean_of_means': se_mean(means), 'se_median_sd': se_boot(sds),
        't_last_median_se': se_boot(t_last),
        'se_converged': se_count(int(sum(f['converged'] for f in fol)), len(fol)),
    }
    # Trials in which every follower stays within SLOT_THRESHOLD_M of its leader once it should
    # have converged (shoal's runs; the reference files do not store it).
    after = [[f.get('dist_leader_max_after_m') for f in r['metrics']['followers']] for r in ok]
    if all(v is not None for a in after for v in a):
        s['runs_near_leader'] = int(sum(all(v <= formation.SLOT_THRESHOLD_M for v in a)
                                        for a in after))
    # Cross-check: formation.py against shoal-log metrics over the same window.
    # With several leaders shoal-log measures the distance to the nearest leader per sample.
    diffs = [abs(f.get('dist_nearest_leader_mean_m', f['dist_leader_mean_m']) -
                 r['metrics']['shoal_log'][str(f['id'])]['dist_leader_mean_m'])
             for r in ok if 'shoal_log' in r['metrics'] for f in r['metrics']['followers']
             if str(f['id']) in r['metrics']['shoal_log'] and
             r['metrics']['shoal_log'][str(f['id'])]['leader_id'] == f['leader_id']]
    s['crosscheck_max'] = float(max(diffs)) if diffs else None
    # The same definition of convergence in both (docs/METRICS.md): one leader, same answer.
    same = [(f['converged'] == r['metrics']['shoal_log'][str(f['id'])].get('converged'))
            for r in ok if 'shoal_log' in r['metrics'] and len(r['metrics']['leader_radius_m']) == 1
            for f in r['metrics']['followers'] if str(f['id']) in r['metrics']['shoal_log']]
    s['crosscheck_converged'] = (int(sum(1 for x in same if not x)), len(same)) if same else None
    slots = collections.defaultdict(list)
    for f in fol:
        slots[alpha_key(f['alpha_deg'])].append(f)
    s['slots'] = {k: {'mean': float(np.mean([f['dist_leader_mean_m'] for f in v])),
                      'se': se_mean([f['dist_leader_mean_m'] for f in v]),
                      'sd': float(np.median([f['dist_leader_sd_m'] for f in v])),
                      'slot_mean': float(np.mean([f['dist_slot_mean_m'] for f in v])),
                      'converged': int(sum(f['converged'] for f in v)), 'n': len(v)}
                  for k, v in sorted(slots.items())}
    # Several leaders: followers per leader, leaders named by their turn so that both
    # simulators' numbering does not matter.
    if len(ok[0]['metrics']['leader_radius_m']) > 1:
        splits = collections.Counter()
        dist_by_turn = collections.defaultdict(list)
        for r in ok:
            turn = r['metrics']['turn']
            c = collections.Counter(turn[str(f['leader_id'])] for f in r['metrics']['followers'])
            splits[(c.get('left', 0), c.get('right', 0))] += 1
            for f in r['metrics']['followers']:
                dist_by_turn[turn[str(f['leader_id'])]].append(f['dist_leader_mean_m'])
        s['split_mode'] = splits.most_common(1)[0][0]
        s['split_mode_count'] = splits.most_common(1)[0][1]
        s['split_mean_left'] = float(np.mean([k[0] for k in splits.elements()]))
        s['split_mean_left_se'] = se_mean([k[0] for k in splits.elements()])
        s['dist_by_turn'] = {k: float(np.mean(v)) for k, v in sorted(dist_by_turn.items())}
        s['dist_by_turn_se'] = bootstrap_se_by_turn(ok)
    return s


def bootstrap_se_by_turn(runs, n=1000):
    """Standard error of the mean distance to the left-/right-turning leader, by resampling
    whole trials (followers of one trial are not independent). Fixed seed: reproducible."""
    rng = np.random.default_rng(0)
    per = []
    for r in runs:
        turn = r['metrics']['turn']
        per.append([(turn[str(f['leader_id'])], f['dist_leader_mean_m'])
                    for f in r['metrics']['followers']])
    means = collections.defaultdict(list)
    for _ in range(n):
        pick = rng.integers(0, len(per), len(per))
        for k in ('left', 'right'):
            v = [d for i in pick for (t, d) in per[i] if t == k]
            if v:
                means[k].append(np.mean(v))
    return {k: float(np.std(v)) for k, v in sorted(means.items())}


def hexagon_holds(metrics, lo=0.38, hi=0.68, sd_max=0.05, every_sample=False):
    """Whether the five non-front slots of one hexagon trial hold: each one's steady mean
    distance to the leader within [lo, hi] and its sd <= sd_max (as the issue describes the
    reference's trial: "five slots 464-610 mm with sd <= 34 mm"); every_sample: also its
    minimum and maximum."""
    fs = [f for f in metrics['followers'] if alpha_key(f['alpha_deg']) != 0]
    if every_sample:
        ok = all(lo <= f['dist_leader_min_m'] and f['dist_leader_max_m'] <= hi for f in fs)
    else:
        ok = all(lo <= f['dist_leader_mean_m'] <= hi for f in fs)
    return ok and all(f['dist_leader_sd_m'] <= sd_max for f in fs)


def longest_contacts(runs):
    """(longest contact with the leader, seed) of each trial, shortest first."""
    return sorted((r['metrics']['longest_contact_with_leader_s'], r['seed'])
                  for r in runs if 'metrics' in r)


def hexagon_rendered_trials(runs, every_sample=False):
    """How many trials hold (hexagon_holds)."""
    return sum(1 for r in runs if 'metrics' in r and hexagon_holds(r['metrics'],
                                                                   every_sample=every_sample))


# ---------------------------------------------------------------------------------------------
# Targets

def fmt_unit(x, unit):
    if x is None:
        return '-'
    return {'mm': '%.1f mm' % (x * 1000.0), 's': '%.1f s' % x, 'n': '%.1f' % x,
            'm': '%.3f m' % x}[unit]


class Targets:
    """Rows of (name, met, numbers, se, tolerance, flag). se: the standard errors of the
    statistic compared, shoal's and the reference's (or the bound's side only); flag: a
    comparison whose tolerance is below twice the combined standard error (a coin toss), or a
    bound the value lies within two standard errors of."""
    def __init__(self):
        self.rows = []
        self.info = []

    @staticmethod
    def _se(se, tol, unit, value=None, bound=None):
        shoal, ref = se if se else (None, None)
        se_text = '%s / %s' % (fmt_unit(shoal, unit), fmt_unit(ref, unit)) if se else '-'
        tol_text = fmt_unit(tol, unit) if tol is not None else '-'
        flag = ''
        if tol is not None and shoal is not None and ref is not None:
            combined = math.hypot(shoal, ref)
            if tol < 2.0 * combined:
                flag = '**tolerance below 2 x combined SE (%s)**' % fmt_unit(combined, unit)
        elif bound is not None and value is not None and shoal:
            if abs(value - bound) < 2.0 * shoal:
                flag = '**within 2 SE of its bound**'
        return se_text, tol_text, flag

    def add(self, name, met, numbers, se=None, tol=None, unit='mm', value=None, bound=None):
        self.rows.append((name, bool(met), numbers) + self._se(se, tol, unit, value, bound))

    def add_info(self, name, met, numbers, se=None, tol=None, unit='mm'):
        """A comparison shown for information, not counted as a target."""
        self.info.append((name, bool(met), numbers) + self._se(se, tol, unit))

    def skip(self, name, why):
        self.rows.append((name, None, why, '-', '-', ''))


def mm(x):
    return '%.1f mm' % (x * 1000.0) if x is not None else 'n/a'


def evaluate(summaries, runs, n_trials, open_loop_radius, open_loop_note,
             more_samples=None, hexagon_more=None):
    t = Targets()
    for name in SECTION5[:4]:
        if name not in summaries:
            continue
        a, b = summaries[name].get('a'), summaries[name].get('b')
        label = '%s (b) vs (a)' % name
        if a is None:
            t.skip(label, 'no reference data')
            continue
        if b is None:
            t.skip(label, 'column (b) not run (shoal-sim has no --profile yet)')
            continue
        t.add(label + ': mean of trial means within 10 mm',
              abs(b['mean_of_means'] - a['mean_of_means']) <= 0.010,
              '%s vs %s' % (mm(b['mean_of_means']), mm(a['mean_of_means'])),
              se=(b['se_mean_of_means'], a['se_mean_of_means']), tol=0.010)
        tol = max(0.005, 0.5 * a['median_sd'])
        t.add(label + ': median trial sd within max(5 mm, 50 %)',
              abs(b['median_sd'] - a['median_sd']) <= tol,
              '%s vs %s' % (mm(b['median_sd']), mm(a['median_sd'])),
              se=(b['se_median_sd'], a['se_median_sd']), tol=tol)
        # With fewer shoal trials than reference trials, the reference's count is scaled.
        a_conv = a['converged'] * b['n_followers'] / a['n_followers']
        t.add(label + ': converged count within 3',
              abs(b['converged'] - a_conv) <= 3,
              '%d/%d vs %d/%d' % (b['converged'], b['n_followers'], a['converged'],
                                  a['n_followers']),
              se=(b['se_converged'], a['se_converged']), tol=3, unit='n')
        t.add(label + ': median convergence time within 20 s',
              abs(b['t_last_median'] - a['t_last_median']) <= 20,
              '%.1f s vs %.1f s' % (b['t_last_median'], a['t_last_median']),
              se=(b['t_last_median_se'], a['t_last_median_se']), tol=20.0, unit='s')
    hx = summaries.get('5_2_hexagon', {})
    a, b = hx.get('a'), hx.get('b')
    if '5_2_hexagon' not in summaries:
        pass
    elif a and b:
        diffs = {k: abs(b['slots'][k]['mean'] - a['slots'][k]['mean'])
                 for k in a['slots'] if k in b['slots']}
        k = max(diffs, key=diffs.get)
        t.add('5_2_hexagon (b) vs (a): every slot\'s mean within 30 mm', diffs[k] <= 0.030,
              'largest difference %s (slot alpha %d: %s vs %s)' % (
                  mm(diffs[k]), k, mm(b['slots'][k]['mean']), mm(a['slots'][k]['mean'])),
              se=(b['slots'][k]['se'], a['slots'][k]['se']), tol=0.030)
        for col, s in (('a', a), ('b', b)):
            front = s['slots'].get(0, {}).get('sd', 0)
            others = max(v['sd'] for k, v in s['slots'].items() if k != 0)
            t.add('5_2_hexagon (%s): front slot (alpha 0) unstable, sd above every other slot\'s'
                  % col, front > others, 'front %s, largest other %s' % (mm(front), mm(others)))
    else:
        t.skip('5_2_hexagon (b) vs (a)', 'column (b) or (a) missing')
    tl = summaries.get('5_2_two_leaders', {})
    a, b = tl.get('a'), tl.get('b')
    if '5_2_two_leaders' not in summaries:
        pass
    elif a and b:
        t.add('5_2_two_leaders (b) vs (a): same split (followers with the left-/right-turning '
              'leader, most common over trials)', a['split_mode'] == b['split_mode'],
              '%s vs %s' % (b['split_mode'], a['split_mode']))

        def by_turn(bb, aa):
            diffs = {k: abs(bb['dist_by_turn'][k] - aa['dist_by_turn'][k])
                     for k in aa['dist_by_turn'] if k in bb['dist_by_turn']}
            k = max(diffs, key=diffs.get) if diffs else None
            text = ', '.join('%s: %s vs %s' % (kk, mm(bb['dist_by_turn'].get(kk)), mm(v))
                             for kk, v in aa['dist_by_turn'].items())
            se = (bb['dist_by_turn_se'].get(k), aa['dist_by_turn_se'].get(k)) if k else None
            return bool(diffs) and max(diffs.values()) <= 0.030, text, se, k

        ok, text, se, k = by_turn(b, a)
        t.add_info('5_2_two_leaders (b) vs (a), %d trials: distances to the leader within 30 mm '
                   '(information: at this sample the tolerance is below twice the combined '
                   'standard error; the %s-turning leader\'s standard errors shown)'
                   % (b['n_runs'], k), ok, text, se=se, tol=0.030)
        more = (more_samples or {}).get('5_2_two_leaders')
        if more:
            ma, mb = more
            n = min(ma['n_runs'], mb['n_runs'])
            ok, text, se, k = by_turn(mb, ma)
            # The most common split flips between (2, 4) and (3, 3) with the sample (the
            # reference's own 30 and 120 trials differ): the mean count is the steadier measure.
            t.add('5_2_two_leaders (b) vs (a), %d trials each: distances to the leader within '
                  '30 mm (standard errors: the %s-turning leader\'s, the larger difference)'
                  % (n, k), ok, text, se=se, tol=0.030)
            t.add('5_2_two_leaders (b) vs (a), %d trials each: followers with the left-turning '
                  'leader within 0.3 per trial on average' % n,
                  abs(mb['split_mean_left'] - ma['split_mean_left']) <= 0.3,
                  '%.2f vs %.2f (most common split %s vs %s)' % (
                      mb['split_mean_left'], ma['split_mean_left'], mb['split_mode'],
                      ma['split_mode']),
                  se=(mb.get('split_mean_left_se'), ma.get('split_mean_left_se')), tol=0.3,
                  unit='n')
    else:
        t.skip('5_2_two_leaders (b) vs (a)', 'column (b) or (a) missing')
    # The shipped law against the paper's law in the same (shoal's) physics, column (m); and
    # the same comparison against (b), the authors' simulator as shoal runs it, for information;
    # and the world's share of (b) against (m): the shipped law (n) and the paper's law (o) in
    # shoal's physics without sideslip, against (b), for information.
    law_vs = (('m', True), ('b', False))
    for col, refs in (('c', law_vs), ('d', law_vs), ('n', (('b', False),)), ('o', (('b', False),))):
        for side in ('outside', 'inside'):
            name = '5_1_%s_zones' % side
            zones = summaries.get(name, {}).get(col)
            for ref_col, target in refs:
                law = summaries.get(name, {}).get(ref_col)
                if not zones or not law:
                    continue
                add = t.add if target else t.add_info
                add('%s (%s) vs (%s): mean of trial means within 15 mm' % (name, col, ref_col),
                    abs(zones['mean_of_means'] - law['mean_of_means']) <= 0.015,
                    '%s vs %s' % (mm(zones['mean_of_means']), mm(law['mean_of_means'])),
                    se=(zones['se_mean_of_means'], law['se_mean_of_means']), tol=0.015)
                tol = 0.3 * law['median_sd']
                add('%s (%s) vs (%s): median trial sd within 30 %%' % (name, col, ref_col),
                    abs(zones['median_sd'] - law['median_sd']) <= tol,
                    '%s vs %s' % (mm(zones['median_sd']), mm(law['median_sd'])),
                    se=(zones['se_median_sd'], law['se_median_sd']), tol=tol)
    for col in ('c', 'd'):
        for side in ('outside', 'inside'):
            tanh = summaries.get('5_1_%s_tanh' % side, {}).get(col)
            zones = summaries.get('5_1_%s_zones' % side, {}).get(col)
            if tanh:
                n = tanh['n_followers']
                t.add('5_1_%s_tanh (%s): converges %d/%d, median sd <= 15 mm' % (side, col, n, n),
                      tanh['converged'] == n and tanh['median_sd'] <= 0.015,
                      '%d/%d, median sd %s' % (tanh['converged'], n, mm(tanh['median_sd'])),
                      se=(tanh['se_median_sd'], None), value=tanh['median_sd'], bound=0.015)
            if zones:
                n = zones['n_followers']
                need = math.ceil(0.9 * n)
                met = zones['converged'] >= need and (tanh is None or
                                                      zones['median_sd'] > tanh['median_sd'])
                t.add('5_1_%s_zones (%s): >= %d/%d converge, median sd above tanh\'s'
                      % (side, col, need, n), met,
                      '%d/%d, median sd %s (tanh %s)' % (
                          zones['converged'], n, mm(zones['median_sd']),
                          mm(tanh['median_sd']) if tanh else 'n/a'),
                      se=(zones['se_converged'], None), unit='n', value=zones['converged'],
                      bound=need)
            for law, s in (('zones', zones), ('tanh', tanh)):
                if s and 'runs_near_leader' in s:
                    n = s['n_runs']
                    need = math.ceil(29 * n / 30)
                    t.add('5_1_%s_%s (%s): in >= %d of %d trials every follower within 0.4 m of '
                          'its leader from %g s on' % (side, law, col, need, n,
                                                       runs[ '5_1_%s_%s' % (side, law)][col][0]
                                                       ['metrics']['converge_by_s']),
                          s['runs_near_leader'] >= need, '%d of %d' % (s['runs_near_leader'], n),
                          se=(se_count(s['runs_near_leader'], n), None), unit='n',
                          value=s['runs_near_leader'], bound=need)
    d = hx.get('d')
    if d:
        rruns = runs['5_2_hexagon']['d']
        n = len(rruns)
        good = hexagon_rendered_trials(rruns)
        strict = hexagon_rendered_trials(rruns, every_sample=True)
        need = math.ceil(0.95 * n)
        t.add('5_2_hexagon (d): in >= %d of %d trials the five non-front slots hold within '
              '380-680 mm (steady mean) with sd <= 50 mm' % (need, n), good >= need,
              '%d of %d (every sample within the band as well: %d of %d)' % (good, n, strict, n),
              se=(se_count(good, n), None), unit='n', value=good, bound=need)
        rad = list(d['radius'].values())[0]
        t.add('5_2_hexagon (d): leader circle radius within 10 %% of its open-loop radius (%s)'
              % open_loop_note, abs(rad - open_loop_radius) <= 0.1 * open_loop_radius,
              '%.3f m vs %.3f m' % (rad, open_loop_radius))
        contacts = longest_contacts(rruns)
        t.add('5_2_hexagon (d): no follower in contact with the leader longer than 2 s, in any '
              'of %d trials' % n, d['longest_leader_contact'] <= 2.0,
              'longest %.2f s (seed %d); next %s' % (
                  contacts[-1][0], contacts[-1][1],
                  ', '.join('%.2f s (seed %d)' % c for c in contacts[-3:-1][::-1])))
    # The same two bounds on a second sample of seeds, which no change was tuned on: how far
    # the first sample's verdicts carry.
    more = [r for r in (hexagon_more or []) if 'metrics' in r]
    if more:
        n = len(hexagon_more)
        seeds = '%d-%d' % (hexagon_more[0]['seed'], hexagon_more[-1]['seed'])
        good = hexagon_rendered_trials(more)
        failing = [r['seed'] for r in hexagon_more
                   if 'metrics' not in r or not hexagon_holds(r['metrics'])]
        need = math.ceil(0.95 * n)
        t.add_info('5_2_hexagon (d), a second sample (seeds %s): in >= %d of %d trials the five '
                   'non-front slots hold' % (seeds, need, n), good >= need,
                   '%d of %d (not holding: %s)' % (good, n, ', '.join(map(str, failing)) or
                                                   'none'),
                   se=(se_count(good, n), None), unit='n')
        contacts = longest_contacts(more)
        over = [c for c in contacts if c[0] > 2.0]
        t.add_info('5_2_hexagon (d), a second sample (seeds %s): no follower in contact with the '
                   'leader longer than 2 s, in any of %d trials' % (seeds, n), not over,
                   'longest %s; %d trial(s) over 2 s' % (
                       ', '.join('%.2f s (seed %d)' % c for c in contacts[-3:][::-1]),
                       len(over)))
    return t


# ---------------------------------------------------------------------------------------------
# Figures

def save(fig, path):
    """A small PNG: rendered at DPI, then reduced to a 64-colour palette."""
    buf = io.BytesIO()
    fig.savefig(buf, dpi=DPI, format='png')
    plt.close(fig)
    buf.seek(0)
    Image.open(buf).convert('RGB').quantize(colors=64).save(path, optimize=True)


def leader_frame(xyz_f, xyz_l, yaw_l):
    rel = xyz_f[:, :2] - xyz_l[:, :2]
    c, s = np.cos(yaw_l), np.sin(yaw_l)
    ahead = rel[:, 0] * c + rel[:, 1] * s
    right = -rel[:, 0] * s + rel[:, 1] * c
    return right, ahead


def fig_5_1(name, runs_by_col, path):
    cols = [c for c in COLUMNS if runs_by_col.get(c) and c not in ABLATIONS]
    fig, axes = plt.subplots(len(cols), 3, figsize=(12, 3.6 * len(cols)), squeeze=False)
    for row, col in enumerate(cols):
        runs = [r for r in runs_by_col[col] if 'metrics' in r]
        ax_lab, ax_rel, ax_d = axes[row]
        cmap = plt.get_cmap('viridis')
        with_traj = [r for r in runs if r.get('traj') is not None]
        for r in with_traj:
            t, xyz, yaw = r['traj']
            ax_lab.plot(xyz[0][:, 0], xyz[0][:, 1], color='tab:blue', lw=0.6, alpha=0.5)
            ax_lab.plot(xyz[1][:, 0], xyz[1][:, 1], color='tab:red', lw=0.5, alpha=0.4)
            right, ahead = leader_frame(xyz[1], xyz[0], yaw[0])
            steady = t >= 100
            ax_rel.plot(right[steady], ahead[steady], lw=0.5, alpha=0.5)
        ax_lab.set_title('%s: lab frame (%d trials)' % (COLUMNS[col], len(with_traj)),
                         fontsize=9)
        ax_lab.set_aspect('equal')
        ax_lab.set_xlabel('x (m)')
        ax_lab.set_ylabel('y (m)')
        ax_lab.invert_yaxis()  # z down: +y is clockwise of +x seen from above
        ax_rel.arrow(0, -0.05, 0, 0.1, width=0.01, color='tab:blue')
        ax_rel.set_xlim(-0.6, 0.6)
        ax_rel.set_ylim(-0.6, 0.6)
        ax_rel.set_aspect('equal')
        ax_rel.set_xlabel('right of the leader (m)')
        ax_rel.set_ylabel('ahead (m)')
        ax_rel.set_title('follower in the leader frame, t >= 100 s', fontsize=9)
        for i, r in enumerate(runs):
            for fid, d in r['dist'].items():
                ax_d.plot(np.arange(len(d)), d / 1000.0, lw=0.5,
                          color=cmap(i / max(1, len(runs) - 1)))
        ax_d.axhline(0.2, color='k', lw=0.8, ls='--')
        ax_d.set_ylim(0, 1.0)
        ax_d.set_xlabel('t (s)')
        ax_d.set_ylabel('distance to the leader (m)')
        ax_d.set_title('%d trials' % len(runs), fontsize=9)
    fig.suptitle(name)
    fig.tight_layout()
    save(fig, path)


def fig_hexagon(runs_by_col, path):
    cols = [c for c in COLUMNS if runs_by_col.get(c) and c not in ABLATIONS]
    fig, axes = plt.subplots(len(cols), 2, figsize=(11, 3.4 * len(cols)), squeeze=False)
    for row, col in enumerate(cols):
        runs = [r for r in runs_by_col[col] if 'metrics' in r]
        if not runs:
            continue
        r = runs[0]
        alpha = {f['id']: alpha_key(f['alpha_deg']) for f in r['metrics']['followers']}
        ax_t, ax_d = axes[row]
        if r.get('traj') is not None:
            t, xyz, yaw = r['traj']
            for i in sorted(xyz):
                ax_t.plot(xyz[i][:, 0], xyz[i][:, 1], lw=1.4 if i not in alpha else 0.6,
                          color='k' if i not in alpha else 'C%d' % (alpha[i] // 60),
                          label='leader' if i not in alpha else 'alpha %d' % alpha[i])
            ax_t.set_aspect('equal')
            ax_t.invert_yaxis()
            ax_t.legend(fontsize=6, ncol=2)
        ax_t.set_title('%s: trial %d' % (COLUMNS[col], r['seed']), fontsize=9)
        for fid, d in sorted(r['dist'].items()):
            ax_d.plot(np.arange(len(d)), d / 1000.0, lw=0.7, color='C%d' % (alpha[fid] // 60),
                      label='alpha %d' % alpha[fid])
        ax_d.axhline(0.5, color='k', lw=0.8, ls='--')
        ax_d.set_ylim(0, 1.5)
        ax_d.set_xlabel('t (s)')
        ax_d.set_ylabel('distance to the leader (m)')
        ax_d.legend(fontsize=6, ncol=3)
    fig.tight_layout()
    save(fig, path)


def fig_two_leaders(runs_by_col, path):
    cols = [c for c in COLUMNS if runs_by_col.get(c) and c not in ABLATIONS]
    fig, axes = plt.subplots(1, len(cols), figsize=(4.2 * len(cols), 4.2), squeeze=False)
    for k, col in enumerate(cols):
        ax = axes[0][k]
        runs = [r for r in runs_by_col[col] if 'metrics' in r and r.get('traj') is not None]
        if not runs:
            continue
        r = runs[0]
        t, xyz, yaw = r['traj']
        turn = r['metrics']['turn']
        for i in sorted(xyz):
            if str(i) in turn:
                ax.plot(xyz[i][:, 0], xyz[i][:, 1], lw=1.6, color='k',
                        ls='-' if turn[str(i)] == 'right' else '--',
                        label='leader %d (%s)' % (i, turn[str(i)]))
            else:
                ax.plot(xyz[i][:, 0], xyz[i][:, 1], lw=0.5, alpha=0.7)
        ax.set_aspect('equal')
        ax.invert_yaxis()
        ax.legend(fontsize=6)
        ax.set_title('%s: trial %d' % (COLUMNS[col], r['seed']), fontsize=9)
    fig.tight_layout()
    save(fig, path)


def fig_hardware(name, r, path):
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    t, xyz, yaw = r['traj']
    leaders = [int(l) for l in r['metrics']['leader_radius_m']]
    others = iter(['tab:red', 'tab:orange', 'tab:green', 'tab:purple', 'tab:brown'])
    colour = {i: 'tab:blue' if i in leaders else next(others) for i in sorted(xyz)}
    for i in sorted(xyz):
        axes[0].plot(xyz[i][:, 0], xyz[i][:, 1], lw=1.0, color=colour[i],
                     label=('leader %d' if i in leaders else 'follower %d') % i)
        axes[2].plot(t, xyz[i][:, 2], lw=0.8, color=colour[i], label='%d' % i)
    axes[0].set_aspect('equal')
    axes[0].invert_yaxis()
    axes[0].legend(fontsize=7)
    axes[0].set_title('%s: top view' % name, fontsize=9)
    for fid, d in sorted(r['dist'].items()):
        axes[1].plot(np.arange(len(d)), d / 1000.0, lw=0.8, color=colour[fid],
                     label='follower %d' % fid)
    axes[1].set_xlabel('t (s)')
    axes[1].set_ylabel('distance to the leader (m)')
    axes[1].legend(fontsize=7)
    axes[2].invert_yaxis()
    axes[2].set_xlabel('t (s)')
    axes[2].set_ylabel('depth (m)')
    fig.tight_layout()
    save(fig, path)


# ---------------------------------------------------------------------------------------------
# Report

DEFINITIONS = """\
All numbers, for the reference and for shoal, come from the same code,
`src/python/shoal/validation/formation.py`, applied to ground-truth trajectories (the reference's
logfiles every 0.5 s; shoal's `SHOAL_TRUTH` via `shoal-log csv`, every perception tick). A
robot's position is its LED1 (upper rear LED); z is down.

Each definition is shoal's one (`docs/METRICS.md`): `shoal-log metrics` computes the same
quantities under the same names (with this window, threshold and time: `--from 200 --threshold
0.4 --converge-by 250`), and the cross-check rows below compare the two.

- **steady window**: t >= 200 s of a 500 s run (0.4 of the duration).
- **distance to the leader**: 3D LED1-to-LED1 distance; per trial its mean and sd over the
  steady window. "median" is the median over trials (and followers), "mean of means" the mean
  of the trial means.
- **slot**: leader LED1 + l (cos(yaw_L + alpha), sin(yaw_L + alpha)), horizontal; alpha from the
  leader's heading, positive to the right. **distance to the slot**: horizontal.
- **t_last** (convergence time): the last time the follower was farther than 0.4 m from its
  slot (0 if never). **converged**: t_last <= 250 s (half the run). **near its leader from
  250 s on**: the 3D distance to the leader at most 0.4 m at every sample from 250 s.
- **leader** of a follower (two leaders): the one it is nearest to (3D) in most of the steady
  window. **split**: followers with the left-turning / right-turning leader (the leaders are
  named by the way they turn, so both simulators' numbering does not matter).
- **leader circle radius**: least-squares circle through the leader's xy track, steady window.
- **contact episode**: a maximal run of consecutive samples with two robots' LED1s closer than
  0.10 m; its length is samples x the median sample interval. "episodes" counts them over all
  pairs and trials; "longest with a leader" is the longest episode involving a leader.
  Not the same as a **collision** (`shoal-log metrics` `collisions`: the two hulls touch), which
  needs the robots' hull shapes and is listed beside them for shoal only.
"""


def fmt_summary_rows(name, summ, cols):
    def cell(col, f):
        s = summ.get(col)
        if s is None:
            return '-'
        try:
            return f(s)
        except (KeyError, TypeError, IndexError):
            return '-'
    rows = [
        ('runs (failed)', lambda s: '%d (%d)' % (s['n_runs'], s['n_failed'])),
        ('distance to the leader, median of trial means', lambda s: mm(s['median_mean'])),
        ('distance to the leader, mean of trial means', lambda s: mm(s['mean_of_means'])),
        ('distance to the leader, median trial sd', lambda s: mm(s['median_sd'])),
        ('distance to the slot, mean', lambda s: mm(s['slot_mean'])),
        ('converged (followers)', lambda s: '%d/%d' % (s['converged'], s['n_followers'])),
        ('trials with every follower converged',
         lambda s: '%d/%d' % (s['runs_all_converged'], s['n_runs'])),
        ('convergence time t_last, median / max',
         lambda s: '%.1f / %.1f s' % (s['t_last_median'], s['t_last_max'])),
        ('contact episodes (all trials)', lambda s: '%d' % s['episodes']),
        ('longest contact with a leader', lambda s: '%.1f s' % s['longest_leader_contact']),
        ('shoal physics collisions (shoal-log)',
         lambda s: '-' if s['shoal_collisions'] is None else '%d' % s['shoal_collisions']),
        ('cross-check: largest difference in mean distance, formation.py vs shoal-log metrics '
         '(same leader; with two leaders, to the nearest leader per sample)',
         lambda s: '-' if s['crosscheck_max'] is None else mm(s['crosscheck_max'])),
        ('cross-check: followers whose `converged` differs, formation.py vs shoal-log metrics '
         '(one leader)',
         lambda s: '-' if s.get('crosscheck_converged') is None else
         '%d of %d' % s['crosscheck_converged']),
        ('leader circle radius, median',
         lambda s: ', '.join('%.3f m' % v if len(s['radius']) == 1 else
                             '%.3f m (%s)' % (v, k.split(' ')[-1])
                             for k, v in s['radius'].items())),
    ]
    if name == '5_2_hexagon':
        keys = sorted({k for s in summ.values() if s for k in s['slots']})
        for k in keys:
            rows.append(('slot alpha %d: mean / median sd%s' % (k, ' (front)' if k == 0 else ''),
                         lambda s, k=k: '%s / %s' % (mm(s['slots'][k]['mean']),
                                                     mm(s['slots'][k]['sd']))))
    if name == '5_2_two_leaders':
        rows.append(('split left/right-turning leader (most common, trials)',
                     lambda s: '%d/%d (%d)' % (s['split_mode'] + (s['split_mode_count'],))))
        rows.append(('followers with the left-turning leader, mean',
                     lambda s: '%.2f' % s['split_mean_left']))
        for turn in ('left', 'right'):
            rows.append(('distance to the %s-turning leader, mean (standard error over trials)'
                         % turn, lambda s, turn=turn: '%s (%s)' % (
                             mm(s['dist_by_turn'][turn]), mm(s['dist_by_turn_se'][turn]))))
    out = ['| | ' + ' | '.join('(%s) %s' % (c, COLUMNS[c]) for c in cols) + ' |',
           '|---|' + '---|' * len(cols)]
    for label, f in rows:
        out.append('| %s | %s |' % (label, ' | '.join(cell(c, f) for c in cols)))
    return out


def write_report(path, ctx):
    L = []
    L.append('# Validation against the authors\' simulator')
    L.append('')
    L.append('Generated by `scripts/validate.py`; do not edit by hand (`make validate` rewrites '
             'it).')
    L.append('')
    L.append('- command: `%s`' % ctx['command'])
    L.append('- machine: %d cores (`nproc`), %s' % (ctx['nproc'], ctx['cpu']))
    L.append('- shoal: binaries in `%s` report version %s (SHOAL_RUN_INFO); these scripts at '
             'commit %s' % (ctx['bin'], ctx['version'], ctx['commit']))
    L.append('- date: %s; the whole run took %.0f s with %d workers (%s)' % (
        ctx['date'], ctx['wall_s'], ctx['jobs'], ctx['timing']))
    L.append('- trials: %d per experiment (trial i = `--seed i`; the shipped rendered hexagon, '
             'column (d), %d, and a second sample of %d for information; its rendered '
             'ablations %d); duration %g s' % (
                 ctx['trials'], ctx['hex_trials'], ctx['hex_more_trials'],
                 ctx['hex_ablation_trials'], ctx['duration']))
    ref = ctx['reference_source']
    if ref:
        L.append('- reference: %s, branch %s, commit %s, %d trials, generated %s with `%s`' % (
            ref['repository'], ref['branch'], ref['commit'], ref['trials'], ref['date'],
            ref['command']))
    L.append('')
    for note in ctx['notes']:
        L.append('> **Note:** %s' % note)
        L.append('')
    L.append('## How each metric is defined')
    L.append('')
    L.append(DEFINITIONS)
    L.append('## Targets')
    L.append('')
    t = ctx['targets']
    met = sum(1 for r in t.rows if r[1] is True)
    missed = sum(1 for r in t.rows if r[1] is False)
    skipped = sum(1 for r in t.rows if r[1] is None)
    flagged = sum(1 for r in t.rows if r[5])
    L.append('%d met, %d missed, %d not evaluated; %d flagged.' % (met, missed, skipped, flagged))
    L.append('')
    L.append('Standard errors: of a mean, sample sd / sqrt(n) over trials (followers); of a '
             'median, by bootstrap over the same (1000 resamples, fixed seed); of a count, '
             'binomial. A comparison is flagged when its tolerance is below twice the combined '
             'standard error sqrt(SE_shoal^2 + SE_ref^2) (the verdict is then a coin toss), a '
             'bound when the value lies within two standard errors of it.')
    L.append('')
    result = {True: 'met', False: '**missed**', None: 'not evaluated'}
    L.append('| target | result | numbers (shoal vs reference where both) | standard error '
             '(shoal / reference) | tolerance | flag |')
    L.append('|---|---|---|---|---|---|')
    for name, ok, numbers, se, tol, flag in t.rows:
        L.append('| %s | %s | %s | %s | %s | %s |' % (name, result[ok], numbers, se, tol, flag))
    L.append('')
    if t.info:
        L.append('Shown for information, not targets:')
        L.append('')
        L.append('| comparison | within | numbers | standard error (shoal / reference) | '
                 'tolerance | flag |')
        L.append('|---|---|---|---|---|---|')
        for name, ok, numbers, se, tol, flag in t.info:
            L.append('| %s | %s | %s | %s | %s | %s |' % (name, 'yes' if ok else 'no', numbers,
                                                          se, tol, flag))
        L.append('')
    L.append('## Section 5 experiments')
    L.append('')
    for name in ctx['experiments']:
        if name not in SECTION5:
            continue
        summ = ctx['summaries'][name]
        cols = [c for c in COLUMNS if c in ctx['columns_run'][name]]
        L.append('### %s' % name)
        L.append('')
        if name in ctx['scenario_notes']:
            L.append(ctx['scenario_notes'][name])
            L.append('')
        L.extend(fmt_summary_rows(name, summ, cols))
        L.append('')
        for err in ctx['errors'].get(name, [])[:5]:
            L.append('- failed run: %s' % err)
        if ctx['errors'].get(name):
            L.append('')
        if name in ctx['figures']:
            L.append('![%s](%s)' % (name, ctx['figures'][name]))
            L.append('')
    if ctx['hardware']:
        L.append('## Section 4 hardware scenarios (shoal, rendered, seed 0)')
        L.append('')
        L.append('The paper\'s numbers are estimates by the robot\'s own vision on hardware; '
                 'shoal\'s are ground truth in simulation (steady window: the last 60 % of the '
                 'run).')
        L.append('')
        for name, h in ctx['hardware'].items():
            L.append('### %s' % name)
            L.append('')
            L.append('Paper: %s' % PAPER_HARDWARE[name]['text'])
            L.append('')
            if 'error' in h:
                L.append('shoal: the run failed: %s' % h['error'])
                L.append('')
                continue
            m = h['metrics']
            for f in m['followers']:
                dz = m['depth_offset'][str(f['id'])]
                L.append('- shoal follower %d (alpha %g, l = %g m): distance to the leader %s '
                         '+- %s (steady), to the slot %s; last farther than 0.4 m from its slot '
                         'at %.1f s; depth offset %s (follower minus leader, max |.| %s)' % (
                             f['id'], f['alpha_deg'], f['lateral_m'],
                             mm(f['dist_leader_mean_m']), mm(f['dist_leader_sd_m']),
                             mm(f['dist_slot_mean_m']), f['t_last_s'], mm(dz['mean']),
                             mm(dz['max_abs'])))
            L.append('')
            L.append(h['verdict'])
            L.append('')
            L.append('![%s](%s)' % (name, h['figure']))
            L.append('')
    with open(path, 'w') as f:
        f.write('\n'.join(L).rstrip() + '\n')


def hardware_verdict(name, m):
    paper = PAPER_HARDWARE[name]
    fol = m['followers']
    d = np.mean([f['dist_leader_mean_m'] for f in fol])
    if paper['dist_leader_m'] is None:
        t_last = max(f['t_last_s'] for f in fol)
        ok = t_last <= 36.0
        return ('shoal %s: the followers were last farther than 0.4 m from their slots at '
                '%.1f s (the paper: the correct formation within the 36 s of Fig. 5); steady '
                'distance to the slot %s.' % ('agrees' if ok else 'differs', t_last,
                                              ', '.join(mm(f['dist_slot_mean_m']) for f in fol)))
    diff = d - paper['dist_leader_m']
    if abs(diff) <= 0.05:
        return 'shoal agrees: mean distance %s against the paper\'s %s.' % (
            mm(d), mm(paper['dist_leader_m']))
    return ('shoal differs: mean distance to the leader %s against the paper\'s about %s '
            '(%+.0f mm)%s.' % (mm(d), mm(paper['dist_leader_m']), diff * 1000,
                               '; simulation has no wakes, vision errors or wall collisions, '
                               'which the paper names as causes' if diff < 0 else ''))


# ---------------------------------------------------------------------------------------------

def git(*args):
    r = subprocess.run(['git', '-C', ROOT] + list(args), capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else 'unknown'


def cpu_model():
    try:
        for line in open('/proc/cpuinfo'):
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return 'unknown CPU'


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--bin', default=os.path.join(ROOT, 'build', 'bin'))
    ap.add_argument('--trials', type=int, default=30)
    ap.add_argument('--hexagon-trials', type=int, default=60,
                    help='trials of the shipped rendered hexagon, column (d)')
    ap.add_argument('--hexagon-more-trials', type=int, default=60,
                    help='a second sample of the shipped rendered hexagon, the seeds after '
                         "column (d)'s, shown for information")
    ap.add_argument('--hexagon-rendered-trials', type=int, default=10,
                    help="trials of the hexagon's rendered ablation columns")
    ap.add_argument('-j', type=int, default=os.cpu_count() or 1)
    ap.add_argument('--experiments', default=','.join(SECTION5 + HARDWARE))
    ap.add_argument('--duration', type=float, default=500.0)
    ap.add_argument('--reference', default=os.path.join(ROOT, 'test', 'validation', 'reference'))
    ap.add_argument('--out', default=os.path.join(ROOT, 'docs'),
                    help='writes OUT/VALIDATION.md and OUT/validation/*.png')
    ap.add_argument('--check', action='store_true',
                    help='evaluate loose bounds (for ctest); exit 1 if one fails')
    ap.add_argument('--keep-logs', metavar='DIR', help='keep the runs in DIR')
    args = ap.parse_args()

    t_start = time.time()
    bin_dir = os.path.abspath(args.bin)
    for exe in ('shoal-sim', 'shoal-log'):
        if not os.access(os.path.join(bin_dir, exe), os.X_OK):
            sys.exit('validate.py: %s not found in %s (build first, or pass --bin DIR)'
                     % (exe, bin_dir))
    experiments = [e for e in args.experiments.split(',') if e]
    unknown = [e for e in experiments if e not in SECTION5 + HARDWARE]
    if unknown:
        sys.exit('validate.py: unknown experiment(s) %s; known: %s' % (
            ', '.join(unknown), ', '.join(SECTION5 + HARDWARE)))
    has_profile = '--profile' in sim_help(bin_dir)
    notes = []
    if not has_profile:
        notes.append('column (b) skipped: `shoal-sim --help` does not list `--profile` in %s; '
                     'its targets are reported as not evaluated.' % bin_dir)
    if args.duration != 500:
        notes.append('shoal runs last %g s (steady window from %g s, converged by %g s); the '
                     'reference data are 500 s runs.' % ((args.duration,) +
                                                          formation.default_windows(
                                                              args.duration)))
    work = args.keep_logs or tempfile.mkdtemp(prefix='shoal-validate-')
    os.makedirs(work, exist_ok=True)
    fig_dir = os.path.join(args.out, 'validation')
    os.makedirs(fig_dir, exist_ok=True)

    # Jobs: every (experiment, column, seed), plus the hardware runs and the open-loop leader.
    jobs = []
    columns_run = {}
    for name in experiments:
        if name not in SECTION5:
            continue
        cols = (['b'] if has_profile else []) + ['c', 'd'] + \
            (['m'] + list(ABLATIONS) if has_profile else [])
        cols = [c for c in cols if name in ONLY.get(c, (name,))]
        columns_run[name] = ['a'] + cols
        for col in cols:
            n = args.trials
            if name == '5_2_hexagon' and col in RENDERED_COLUMNS:
                n = args.hexagon_trials if col == 'd' else args.hexagon_rendered_trials
            for seed in range(n):
                jobs.append({'exp': name, 'col': col, 'seed': seed, 'bin': bin_dir,
                             'scenario': scenario_path(name), 'duration': args.duration,
                             'profile': PROFILES.get(col),
                             'sets': ABLATIONS.get(col, REFERENCE_SETS.get(name, [])
                                                   if col == 'b' else []),
                             'perception': 'rendered' if col in RENDERED_COLUMNS else 'analytic',
                             'traj': name.startswith('5_1') or seed < TRAJ_TRIALS,
                             'work': work, 'keep_logs': bool(args.keep_logs)})
    # The larger sample where the reference has one: column (b) for the trials beyond --trials.
    more_refs = {}
    for name in experiments:
        mr = load_more_reference(args.reference, name) if name in SECTION5 else None
        if mr is None or not has_profile:
            continue
        more_refs[name] = mr
        for seed in range(args.trials, len(mr['runs'])):
            jobs.append({'exp': name, 'col': 'b_more', 'seed': seed, 'bin': bin_dir,
                         'scenario': scenario_path(name), 'duration': args.duration,
                         'profile': PROFILES['b'], 'sets': REFERENCE_SETS.get(name, []),
                         'perception': 'analytic', 'traj': False, 'work': work,
                         'keep_logs': bool(args.keep_logs)})
    if '5_2_hexagon' in experiments and not args.check:
        for seed in range(args.hexagon_trials, args.hexagon_trials + args.hexagon_more_trials):
            jobs.append({'exp': '5_2_hexagon', 'col': 'd_more', 'seed': seed, 'bin': bin_dir,
                         'scenario': scenario_path('5_2_hexagon'), 'duration': args.duration,
                         'perception': 'rendered', 'traj': False, 'work': work,
                         'keep_logs': bool(args.keep_logs)})
    for name in experiments:
        if name in HARDWARE:
            jobs.append({'exp': name, 'col': 'hw', 'seed': 0, 'bin': bin_dir,
                         'scenario': scenario_path(name), 'duration': None,
                         'perception': 'rendered', 'traj': True, 'work': work,
                         'keep_logs': bool(args.keep_logs)})
    if '5_2_hexagon' in experiments:
        jobs.append({'exp': '5_2_hexagon', 'col': 'open-loop', 'seed': 0, 'bin': bin_dir,
                     'scenario': leader_only_scenario('5_2_hexagon', work),
                     'duration': args.duration, 'perception': 'analytic', 'traj': True,
                     'work': work, 'keep_logs': bool(args.keep_logs)})
    # Longest first (rendered, many robots) so that the pool ends together.
    cost = dict({c: 3 for c in RENDERED_COLUMNS}, hw=3, b=1, b_more=1, d_more=3, c=1, e=1, f=1,
                g=1, m=1, n=1, o=1)
    cost['open-loop'] = 1
    jobs.sort(key=lambda j: -cost[j['col']] * (4 if j['exp'].startswith('5_2') else 1))
    timing = collections.defaultdict(float)
    results = collections.defaultdict(lambda: collections.defaultdict(list))
    with multiprocessing.Pool(args.j) as pool:
        for k, r in enumerate(pool.imap_unordered(run_shoal, jobs), 1):
            results[r['exp']][r['col']].append(r)
            timing[r['col']] += r.get('wall_s', 0.0)
            if k % max(1, len(jobs) // 10) == 0 or k == len(jobs):
                print('validate.py: %d/%d runs done, %.0f s' % (k, len(jobs),
                                                               time.time() - t_start),
                      file=sys.stderr, flush=True)
    for e in results.values():
        for runs in e.values():
            runs.sort(key=lambda r: r['seed'])
    sim_wall = time.time() - t_start

    # Reference, summaries, targets.
    summaries, runs, errors, figures = {}, {}, {}, {}
    check_problems = []
    reference_source = None
    scenario_notes = {}
    for name in experiments:
        if name not in SECTION5:
            continue
        ref = load_reference(args.reference, name)
        cols = {c: results[name][c] for c in results[name] if c in COLUMNS}
        if ref is not None:
            cols['a'] = ref['runs']
            reference_source = reference_source or ref['doc']['source']
            if args.check:
                check_problems += check_reference(ref, name)
            exp = ref['doc']['experiment']
            scenario_notes[name] = (
                'Reference: FastSim `%s`, %s law, leader(s) %s; follower slots %s.' % (
                    exp['fastsim_experiment'], exp['follower_law'],
                    '; '.join('%d turns %s at depth %.2f m' % (l['id'], l['turn'].split(' ')[0],
                                                              l['depth_target_m'])
                              for l in exp['leaders']),
                    ', '.join('%d: alpha %g, l %g m' % (f['id'], f['alpha_deg'], f['lateral_m'])
                              for f in exp['followers'])))
        else:
            notes.append('no reference data for %s in %s' % (name, args.reference))
            if args.check:
                check_problems.append('no reference data for %s' % name)
        shoal_runs = [r for c in ('b', 'c', 'd') for r in cols.get(c, []) if 'metrics' in r]
        if shoal_runs:
            m = shoal_runs[0]['metrics']
            scenario_notes[name] = (scenario_notes.get(name, '') + ' shoal (`%s`): leader(s) %s; '
                                    'follower slots %s.' % (
                                        os.path.relpath(scenario_path(name), ROOT),
                                        ', '.join('%s turns %s' % kv for kv in m['turn'].items()),
                                        ', '.join('%d: alpha %g, l %g m' % (
                                            f['id'], f['alpha_deg'], f['lateral_m'])
                                            for f in m['followers']))).strip()
        runs[name] = cols
        summaries[name] = {c: summarize(v) for c, v in cols.items()}
        errors[name] = ['(%s) seed %d: %s' % (r['col'], r['seed'], r['error'])
                        for c, v in cols.items() if c != 'a' for r in v if 'error' in r]
        fig = os.path.join(fig_dir, name + '.png')
        if name.startswith('5_1'):
            fig_5_1(name, cols, fig)
        elif name == '5_2_hexagon':
            fig_hexagon(cols, fig)
        else:
            fig_two_leaders(cols, fig)
        figures[name] = os.path.relpath(fig, args.out)

    more_samples = {}
    for name, mr in more_refs.items():
        b_runs = results[name].get('b', []) + results[name].get('b_more', [])
        sb = summarize(sorted(b_runs, key=lambda r: r['seed']))
        sa = summarize(mr['runs'])
        if sa and sb:
            more_samples[name] = (sa, sb)
            more_source = mr['doc']['source']
            notes.append('%s: a second reference sample of %d trials (`%s`, generated %s with '
                         '`%s`) against column (b) at %d trials.' % (
                             name, sa['n_runs'], os.path.relpath(
                                 os.path.join(args.reference, 'more', name + '.json'), ROOT),
                             more_source['date'], more_source['command'], sb['n_runs']))

    open_loop_radius, open_loop_note = 0.97, '0.97 m from BLUEBOT.md'
    ol = results.get('5_2_hexagon', {}).get('open-loop')
    if ol and 'metrics' in ol[0]:
        open_loop_radius = list(ol[0]['metrics']['leader_radius_m'].values())[0]
        open_loop_note = 'the leader alone, analytic, %.3f m' % open_loop_radius
    targets = evaluate(summaries, runs, args.trials, open_loop_radius, open_loop_note,
                       more_samples, results.get('5_2_hexagon', {}).get('d_more'))

    hardware = collections.OrderedDict()
    for name in HARDWARE:
        if name not in experiments:
            continue
        r = results[name]['hw'][0]
        if 'metrics' in r:
            fig = os.path.join(fig_dir, name + '.png')
            fig_hardware(name, r, fig)
            r['figure'] = os.path.relpath(fig, args.out)
            r['verdict'] = hardware_verdict(name, r['metrics'])
        hardware[name] = r

    check_held = []
    if args.check:
        for name in experiments:
            a_runs, b_runs = runs.get(name, {}).get('a'), results.get(name, {}).get('b')
            if name not in SECTION5[:4] or not has_profile:  # the 5.1 targets, as evaluate()
                continue
            if not a_runs or not b_runs:
                check_problems.append('%s: no %s to compare' % (
                    name, 'reference data' if not a_runs else 'column (b) runs'))
                continue
            p, h = check_against_reference(name, a_runs, b_runs)
            check_problems += p
            check_held += h
        for name in experiments:
            for col in ('c', 'd'):
                for r in results.get(name, {}).get(col, []):
                    if 'error' in r:
                        check_problems.append('%s (%s) seed %d: %s' % (name, col, r['seed'],
                                                                       r['error']))
                        continue
                    if name.endswith('_tanh'):
                        for f in r['metrics']['followers']:
                            if f['final_dist_slot_m'] > formation.SLOT_THRESHOLD_M:
                                check_problems.append(
                                    '%s (%s) seed %d: follower %d ends %.3f m from its slot '
                                    '(bound 0.4 m)' % (name, col, r['seed'], f['id'],
                                                       f['final_dist_slot_m']))
                    for f in r['metrics']['followers']:  # the two reductions agree
                        sl = r['metrics']['shoal_log'].get(str(f['id']))
                        mine = f.get('dist_nearest_leader_mean_m', f['dist_leader_mean_m'])
                        if sl and sl['leader_id'] == f['leader_id'] and \
                                abs(sl['dist_leader_mean_m'] - mine) > 0.01:
                            check_problems.append(
                                '%s (%s) seed %d: follower %d mean distance %.4f (formation.py) '
                                'vs %.4f (shoal-log metrics)' % (
                                    name, col, r['seed'], f['id'], mine,
                                    sl['dist_leader_mean_m']))
                        if sl and len(r['metrics']['leader_radius_m']) == 1 and \
                                sl.get('converged') != f['converged']:
                            check_problems.append(
                                '%s (%s) seed %d: follower %d converged %s (formation.py) vs %s '
                                '(shoal-log metrics): one definition, docs/METRICS.md' % (
                                    name, col, r['seed'], f['id'], f['converged'],
                                    sl.get('converged')))

    versions = [r['metrics']['version'] for e in results.values() for v in e.values()
                for r in v if 'metrics' in r and r['metrics'].get('version')]
    ctx = {
        'command': ' '.join(shlex.quote(a) for a in
                            [os.path.relpath(sys.argv[0], ROOT)] + sys.argv[1:]),
        'nproc': os.cpu_count(), 'cpu': cpu_model(), 'bin': bin_dir,
        'version': versions[0] if versions else 'unknown', 'commit': git('rev-parse', 'HEAD'),
        'date': datetime.datetime.now().astimezone().isoformat(timespec='seconds'),
        'wall_s': time.time() - t_start, 'jobs': args.j,
        'timing': 'runs and reduction %.0f s; summed per-run wall time: %s' % (
            sim_wall, ', '.join('%s %.0f s' % (k, v) for k, v in sorted(timing.items()))),
        'trials': args.trials, 'hex_trials': args.hexagon_trials,
        'hex_more_trials': len(results.get('5_2_hexagon', {}).get('d_more', [])),
        'hex_ablation_trials': args.hexagon_rendered_trials,
        'duration': args.duration, 'reference_source': reference_source, 'notes': notes,
        'targets': targets, 'experiments': experiments, 'summaries': summaries,
        'columns_run': columns_run, 'errors': errors, 'figures': figures,
        'hardware': hardware, 'scenario_notes': scenario_notes,
    }
    report = os.path.join(args.out, 'VALIDATION.md')
    write_report(report, ctx)
    if not args.keep_logs:
        shutil.rmtree(work, ignore_errors=True)
    print('validate.py: wrote %s (%d met, %d missed) in %.0f s' % (
        report, sum(1 for r in targets.rows if r[1] is True),
        sum(1 for r in targets.rows if r[1] is False), time.time() - t_start))
    if args.check:
        for h in check_held:
            print('check held: ' + h)
        for p in check_problems:
            print('CHECK FAILED: ' + p)
        if check_problems:
            sys.exit(1)
        print('validate.py --check: all bounds hold')


if __name__ == '__main__':
    main()
