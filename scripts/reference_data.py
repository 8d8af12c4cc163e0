#!/usr/bin/python3
"""Runs the authors' simulator (FastSim) for the paper's section 5 experiments and writes the
reference data that scripts/validate.py compares shoal with.

  scripts/reference_data.py FASTSIM_DIR [--trials 30] [--out test/validation/reference]
                            [--commit SHA] [-j 2]

Each trial runs in its own temporary copy of FASTSIM_DIR (FastSim writes logfiles/ beside
itself), with simulation.py's trial loop patched to run exactly trial i (which seeds Python's
and NumPy's generators with i, as the unpatched loop does) and its calls to the absent
animation/plot scripts turned off. The slots, leaders and depths are read from each experiment
file. Output per experiment KEY in --out:
  KEY.json           source block, experiment description, per-trial metrics (formation.py);
  KEY_distance.csv   trial, id, leader, then the distance to the leader (mm, integer) at
                     t = 0, 1, ..., 500 s;
  KEY_traj.csv       trials 0..2: trial, t_s, id, x_m, y_m, z_m, yaw_rad at 1 s.
"""
import argparse
import datetime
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

# shoal.validation from the build tree's package: PYTHONPATH, else build/python.
sys.path.append(os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'build',
                             'python'))
from shoal.validation import formation  # noqa: E402

REPOSITORY = 'https://github.com/Princeton-SSR/FastSim'
BRANCH = 'Ko'
DURATION_S = 500.0
TRAJ_TRIALS = 3

# FastSim experiment file -> the shoal scenario it corresponds to.
EXPERIMENTS = [
    ('exp1', '5_1_outside_zones'),
    ('exp2', '5_1_inside_zones'),
    ('exp3', '5_1_outside_tanh'),
    ('exp4', '5_1_inside_tanh'),
    ('exp5', '5_2_hexagon'),
    ('fish_LF_angle9', '5_2_two_leaders'),
]


class _Self:
    def __init__(self, i):
        self.id = i


def describe(fastsim_dir, name):
    """Reads an experiment file: robots, leaders, each follower's slot, leader motions, depths."""
    path = os.path.join(fastsim_dir, 'heap', 'fishfood', name + '.py')
    src = open(path).read()
    n_fish = int(re.search(r'^N_fish\s*=\s*(\d+)', src, re.M).group(1))
    m = re.search(r'^N_leader\s*=\s*(\d+)', src, re.M)
    n_leader = int(m.group(1)) if m else 1
    move = src[src.index('def move('):]
    lateral_mm = float(re.search(r'^\s*distance\s*=\s*([\d.]+)', move, re.M).group(1))
    angle_expr = re.search(
        r'self\.translate\(\s*r_move_g(?:\[[^\]]*\])?\s*,\s*heading_vector(?:\[[^\]]*\])?\s*,'
        r'\s*(.+?)\s*,\s*distance\)',
        move).group(1)
    spins = re.findall(r'self\.spin\(\s*([\d.]+)\s*,\s*([\d.]+)\s*,\s*(True|False)\)', move)
    depths = re.findall(r'self\.depth_ctrl_psensor\(\s*([\d.]+)\s*,\s*([\d.]+)\)', move)
    leaders = []
    for lid in range(n_leader):
        caudal, pect, cw = spins[lid] if n_leader > 1 else spins[0]
        leaders.append({'id': lid, 'caudal_gain': float(caudal), 'pectoral_gain': float(pect),
                        'turn': 'right (clockwise from above, yaw increasing)' if cw == 'True'
                        else 'left (counterclockwise from above, yaw decreasing)',
                        'depth_target_m': float(depths[0][0]) / 1000.0})
    followers = []
    for fid in range(n_leader, n_fish):
        # FastSim rotates the leader's heading by this angle in the robot frame (x forward,
        # y right): positive is to the right, the same sign as formation.py's alpha.
        alpha_deg = float(eval(angle_expr, {'__builtins__': {}}, {'self': _Self(fid)}))
        followers.append({'id': fid, 'alpha_deg': alpha_deg, 'lateral_m': lateral_mm / 1000.0})
    law = 'tanh' if re.search(r'^\s*magnitude = np\.tanh', move, re.M) else 'zones'
    return {'fastsim_experiment': name, 'robots': n_fish, 'leaders': leaders,
            'followers': followers, 'slot_angle_expression': angle_expr.strip(),
            'follower_law': law, 'nearest_leader': n_leader > 1}


def patch_simulation(path):
    src = open(path).read()
    loop = 'for i_trial in range(no_trial):'
    assert loop in src, 'simulation.py: trial loop not found'
    src = src.replace(loop, 'for i_trial in range(int(sys.argv[2]), int(sys.argv[3])):')
    # The animation, recording and plotting scripts are not part of the reference copy.
    src = src.replace('os.system(', '(lambda *_: 0)(')
    open(path, 'w').write(src)


def run_trial(job):
    fastsim_dir, name, trial = job
    tmp = tempfile.mkdtemp(prefix='fastsim-')
    try:
        copy = os.path.join(tmp, 'fastsim')
        shutil.copytree(fastsim_dir, copy, ignore=shutil.ignore_patterns('logfiles', '.git'))
        heap = os.path.join(copy, 'heap')
        patch_simulation(os.path.join(heap, 'simulation.py'))
        os.makedirs(os.path.join(heap, 'logfiles'), exist_ok=True)
        t0 = time.time()
        subprocess.run([sys.executable, 'simulation.py', name, str(trial), str(trial + 1)],
                       cwd=heap, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        wall = time.time() - t0
        logs = [f for f in os.listdir(os.path.join(heap, 'logfiles'))
                if f.endswith('_%d_data.txt' % trial)]
        assert len(logs) == 1, logs
        traj = formation.load_fastsim(os.path.join(heap, 'logfiles', logs[0]))
        return trial, traj, wall
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def reduce_trial(desc, traj):
    leader_ids = [l['id'] for l in desc['leaders']]
    followers = [(f['id'], math.radians(f['alpha_deg']), f['lateral_m'])
                 for f in desc['followers']]
    steady, conv = formation.default_windows(DURATION_S)
    return formation.run_metrics(traj, leader_ids, followers, steady, conv)


def round_floats(x, nd=6):
    if isinstance(x, float):
        return round(x, nd)
    if isinstance(x, dict):
        return {k: round_floats(v, nd) for k, v in x.items()}
    if isinstance(x, list):
        return [round_floats(v, nd) for v in x]
    return x


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('fastsim_dir')
    ap.add_argument('--trials', type=int, default=30)
    ap.add_argument('--out', default='test/validation/reference')
    ap.add_argument('--commit', help='FastSim commit (default: git -C FASTSIM_DIR rev-parse HEAD)')
    ap.add_argument('-j', type=int, default=2, help='parallel trials (default 2)')
    ap.add_argument('--experiments', help='comma-separated FastSim experiment names (default all)')
    args = ap.parse_args()

    fastsim_dir = os.path.abspath(args.fastsim_dir)
    commit = args.commit
    if not commit:
        r = subprocess.run(['git', '-C', fastsim_dir, 'rev-parse', 'HEAD'],
                           capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit('reference_data.py: %s is not a git checkout; pass the FastSim commit '
                     'with --commit SHA' % fastsim_dir)
        commit = r.stdout.strip()
    command = ' '.join(shlex.quote(a) for a in [os.path.relpath(sys.argv[0])] + sys.argv[1:])
    wanted = args.experiments.split(',') if args.experiments else [e for e, _ in EXPERIMENTS]
    os.makedirs(args.out, exist_ok=True)

    t_all = time.time()
    with multiprocessing.Pool(args.j) as pool:
        for name, key in EXPERIMENTS:
            if name not in wanted:
                continue
            desc = describe(fastsim_dir, name)
            t0 = time.time()
            jobs = [(fastsim_dir, name, i) for i in range(args.trials)]
            results = sorted(pool.map(run_trial, jobs), key=lambda r: r[0])
            elapsed = time.time() - t0
            trials, dist_rows, traj_rows = [], [], []
            for trial, traj, wall in results:
                m = reduce_trial(desc, traj)
                m['trial'] = trial
                m['fastsim_wall_s'] = round(wall, 2)
                trials.append(m)
                for f in m['followers']:
                    ts, d = formation.distance_series(traj, f['id'], f['leader_id'])
                    dist_rows.append([trial, f['id'], f['leader_id']] +
                                     [int(round(v * 1000)) for v in d])
                if trial < TRAJ_TRIALS:
                    r = formation.resample(traj)
                    for k, t in enumerate(r.t):
                        for i in r.ids:
                            x, y, z = r.xyz[i][k]
                            traj_rows.append('%d,%g,%d,%.3f,%.3f,%.3f,%.3f' %
                                             (trial, t, i, x, y, z, r.yaw[i][k]))
            doc = {
                'source': {
                    'repository': REPOSITORY, 'branch': BRANCH, 'commit': commit,
                    'command': command,
                    'date': datetime.datetime.now().astimezone().isoformat(timespec='seconds'),
                    'trials': args.trials,
                    'note': 'generated by running FastSim (MIT licence); trial i seeds random '
                            'and numpy.random with i; rows every 0.5 s',
                    'wall_s': round(elapsed, 1), 'workers': args.j,
                },
                'scenario': key, 'duration_s': DURATION_S, 'experiment': desc,
                'trials': round_floats(trials),
            }
            with open(os.path.join(args.out, key + '.json'), 'w') as f:
                json.dump(doc, f, indent=1)
                f.write('\n')
            with open(os.path.join(args.out, key + '_distance.csv'), 'w') as f:
                n = len(dist_rows[0]) - 3
                f.write('trial,id,leader,' + ','.join('d%d_mm' % s for s in range(n)) + '\n')
                for row in dist_rows:
                    f.write(','.join(str(v) for v in row) + '\n')
            with open(os.path.join(args.out, key + '_traj.csv'), 'w') as f:
                f.write('trial,t_s,id,x_m,y_m,z_m,yaw_rad\n')
                f.write('\n'.join(traj_rows) + '\n')
            print('%s (%s): %d trials in %.1f s' % (key, name, args.trials, elapsed), flush=True)
    print('total %.1f s with %d workers' % (time.time() - t_all, args.j))


if __name__ == '__main__':
    main()
