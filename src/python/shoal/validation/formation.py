"""Formation metrics shared by the reference data (FastSim) and shoal's logs.

Pure functions over trajectories: the same code reduces both simulators, so their numbers are
comparable. Units: s, m, rad. World frame: z down, yaw from +x toward +y; a robot's position is
its LED1 (upper rear LED). A follower's slot is (alpha, l): alpha from the leader's heading,
positive to the right (toward +y when the heading is +x); the slot sits at leader LED1 +
l * (cos(yaw_L + alpha), sin(yaw_L + alpha)) horizontally.

Definitions (shoal's one set, docs/METRICS.md; also printed in docs/VALIDATION.md):
- steady window: t >= steady_from_s (200 s of a 500 s run; 0.4 of the duration in general);
- distance to the leader: 3D LED1-to-LED1 distance, mean and sd over the steady window;
- distance to the slot: horizontal, mean and sd over the steady window;
- t_last: the last sample time the follower was farther than 0.4 m from its slot (0 if never);
  converged: t_last <= converge_by_s (250 s of 500 s: held within 0.4 m for the last half);
- a follower's leader (several leaders): the leader it is nearest to (3D) in most samples of
  the steady window;
- leader circle radius: least-squares (Kasa) circle through its xy track in the steady window;
- contact episode: a maximal run of consecutive samples in which two robots' LED1s are closer
  than 0.10 m (3D); its length is the number of samples times the median sample interval.
"""
import csv
import math

import numpy as np

SLOT_THRESHOLD_M = 0.4
CONTACT_THRESHOLD_M = 0.10


class Trajectories:
    """Sampled trajectories: t (n,), and per robot id xyz (n, 3) and yaw (n,)."""

    def __init__(self, t, xyz, yaw, leds_on=None):
        self.t = np.asarray(t, dtype=float)
        self.leds_on = dict(leds_on or {})
        self.xyz = {int(k): np.asarray(v, dtype=float) for k, v in xyz.items()}
        self.yaw = {int(k): np.asarray(v, dtype=float) for k, v in yaw.items()}
        for k in self.xyz:
            assert self.xyz[k].shape == (len(self.t), 3), (k, self.xyz[k].shape)
            assert self.yaw[k].shape == (len(self.t),), (k, self.yaw[k].shape)

    @property
    def ids(self):
        return sorted(self.xyz)

    def duration(self):
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0


def default_windows(duration_s):
    """(steady_from_s, converge_by_s) for a run of duration_s: 200 and 250 s for 500 s."""
    return 0.4 * duration_s, 0.5 * duration_s


# ---------------------------------------------------------------------------------------------
# Loaders

def load_fastsim(path, period_s=0.5):
    """A FastSim logfile (<stamp>_<trial>_data.txt): one row per swarm update, x, y, z, phi of
    every robot (mm, mm, mm, rad; z down), then the velocities. Row k is at t = period_s * k."""
    data = np.loadtxt(path, delimiter=',', ndmin=2)
    n_robots = data.shape[1] // 8
    t = np.arange(data.shape[0]) * period_s
    xyz, yaw = {}, {}
    for i in range(n_robots):
        xyz[i] = data[:, 4 * i:4 * i + 3] / 1000.0
        yaw[i] = data[:, 4 * i + 3]
    return Trajectories(t, xyz, yaw)


def load_truth_csv(path):
    """shoal-log's truth.csv (utime, tick, id, x_m, y_m, z_m, yaw_rad, ...): one row per robot
    and tick. Ticks missing a robot are dropped."""
    rows = {}
    with open(path, newline='') as f:
        reader = csv.DictReader(f)
        for r in reader:
            tick = int(r['tick'])
            rows.setdefault(tick, {})[int(r['id'])] = (
                int(r['utime']), float(r['x_m']), float(r['y_m']), float(r['z_m']),
                float(r['yaw_rad']), int(r.get('leds_on') or 0))
    ids = sorted({i for tk in rows.values() for i in tk})
    ticks = [k for k in sorted(rows) if len(rows[k]) == len(ids)]
    t = np.array([rows[k][ids[0]][0] * 1e-6 for k in ticks])
    xyz = {i: np.array([rows[k][i][1:4] for k in ticks]).reshape(-1, 3) for i in ids}
    yaw = {i: np.array([rows[k][i][4] for k in ticks]) for i in ids}
    # A leader is a robot whose LEDs are on (followers' are off).
    leds = {i: any(rows[k][i][5] for k in ticks) for i in ids}
    return Trajectories(t, xyz, yaw, leds)


# ---------------------------------------------------------------------------------------------
# Geometry

def slot_xy(leader_xyz, leader_yaw, alpha_rad, lateral_m):
    """Horizontal slot position (n, 2) for a leader track."""
    a = np.asarray(leader_yaw) + alpha_rad
    return leader_xyz[:, :2] + lateral_m * np.stack([np.cos(a), np.sin(a)], axis=1)


def distance_3d(traj, i, j):
    return np.linalg.norm(traj.xyz[i] - traj.xyz[j], axis=1)


def circle_fit(xy):
    """Least-squares circle (Kasa) through points xy (n, 2): (xc, yc, r)."""
    xy = np.asarray(xy, dtype=float)
    x, y = xy[:, 0], xy[:, 1]
    a = np.stack([x, y, np.ones_like(x)], axis=1)
    b = x * x + y * y
    (c0, c1, c2), *_ = np.linalg.lstsq(a, b, rcond=None)
    xc, yc = c0 / 2.0, c1 / 2.0
    return float(xc), float(yc), float(math.sqrt(max(c2 + xc * xc + yc * yc, 0.0)))


def last_time_beyond(t, d, threshold):
    """The last time d > threshold (0 if never)."""
    idx = np.nonzero(d > threshold)[0]
    return float(t[idx[-1]]) if len(idx) else 0.0


def runs_below(mask):
    """Maximal runs of True in mask: list of (start, stop) index pairs, stop exclusive."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return list(zip(edges[0::2].tolist(), edges[1::2].tolist()))


def sample_interval(t):
    return float(np.median(np.diff(t))) if len(t) > 1 else 0.0


# ---------------------------------------------------------------------------------------------
# Metrics

def nearest_leader(traj, fid, leader_ids, mask):
    """The leader fid is nearest to (3D) in most samples where mask is True."""
    if len(leader_ids) == 1:
        return leader_ids[0]
    d = np.stack([distance_3d(traj, fid, lid)[mask] for lid in leader_ids])
    counts = np.bincount(np.argmin(d, axis=0), minlength=len(leader_ids))
    return leader_ids[int(np.argmax(counts))]


def follower_metrics(traj, fid, lid, alpha_rad, lateral_m, steady_from_s, converge_by_s,
                     threshold_m=SLOT_THRESHOLD_M):
    """Distance to the leader and to the slot, t_last and converged for one follower."""
    steady = traj.t >= steady_from_s
    d_leader = distance_3d(traj, fid, lid)
    slot = slot_xy(traj.xyz[lid], traj.yaw[lid], alpha_rad, lateral_m)
    d_slot = np.linalg.norm(traj.xyz[fid][:, :2] - slot, axis=1)
    t_last = last_time_beyond(traj.t, d_slot, threshold_m)
    ds, dl = d_slot[steady], d_leader[steady]
    return {
        'id': fid, 'leader_id': lid,
        'alpha_deg': round(math.degrees(alpha_rad), 6), 'lateral_m': lateral_m,
        'dist_leader_mean_m': float(dl.mean()), 'dist_leader_sd_m': float(dl.std()),
        'dist_leader_min_m': float(dl.min()), 'dist_leader_max_m': float(dl.max()),
        'dist_slot_mean_m': float(ds.mean()), 'dist_slot_sd_m': float(ds.std()),
        'final_dist_slot_m': float(d_slot[-1]),
        # The farthest from the leader once it should have converged (t >= converge_by_s).
        'dist_leader_max_after_m': float(d_leader[traj.t >= converge_by_s].max())
        if (traj.t >= converge_by_s).any() else float('nan'),
        't_last_s': t_last, 'converged': bool(t_last <= converge_by_s),
    }


def contact_episodes(traj, threshold_m=CONTACT_THRESHOLD_M):
    """Every contact episode between two robots: list of dicts a, b, t_start_s, length_s."""
    dt = sample_interval(traj.t)
    out = []
    ids = traj.ids
    for ia, a in enumerate(ids):
        for b in ids[ia + 1:]:
            for s, e in runs_below(distance_3d(traj, a, b) < threshold_m):
                out.append({'a': a, 'b': b, 't_start_s': float(traj.t[s]),
                            'length_s': (e - s) * dt})
    return out


def run_metrics(traj, leader_ids, followers, steady_from_s, converge_by_s):
    """All metrics of a run. followers: list of (id, alpha_rad, lateral_m). With several
    leaders each follower is measured against the leader it is nearest to most of the window."""
    steady = traj.t >= steady_from_s
    out_f = []
    for fid, alpha, lat in followers:
        lid = nearest_leader(traj, fid, list(leader_ids), steady)
        fm = follower_metrics(traj, fid, lid, alpha, lat, steady_from_s, converge_by_s)
        if len(leader_ids) > 1:
            # The distance to whichever leader is nearest at each sample (what shoal-log
            # metrics reports with several leaders), beside the distance to its leader.
            d = np.min([distance_3d(traj, fid, l)[steady] for l in leader_ids], axis=0)
            fm['dist_nearest_leader_mean_m'] = float(d.mean())
        out_f.append(fm)
    radii = {}
    for lid in leader_ids:
        radii[str(lid)] = circle_fit(traj.xyz[lid][steady, :2])[2]
    episodes = contact_episodes(traj)
    with_leader = [e['length_s'] for e in episodes
                   if e['a'] in leader_ids or e['b'] in leader_ids]
    split = {str(lid): sum(1 for f in out_f if f['leader_id'] == lid) for lid in leader_ids}
    return {
        'steady_from_s': steady_from_s, 'converge_by_s': converge_by_s,
        'followers': out_f, 'leader_radius_m': radii, 'split': split,
        'contact_episodes': len(episodes),
        'longest_contact_with_leader_s': max(with_leader) if with_leader else 0.0,
    }


def turn_direction(traj, i):
    """'right' if robot i's yaw increases overall (clockwise seen from above, z down), else
    'left'."""
    return 'right' if np.unwrap(traj.yaw[i])[-1] >= traj.yaw[i][0] else 'left'


def depth_offset(traj, fid, lid, steady_from_s):
    """Follower minus leader depth over the steady window (positive: deeper): mean, max |.|."""
    dz = (traj.xyz[fid][:, 2] - traj.xyz[lid][:, 2])[traj.t >= steady_from_s]
    return {'mean': float(dz.mean()), 'max_abs': float(np.abs(dz).max())}


def distance_series(traj, fid, lid, step_s=1.0):
    """Distance to the leader resampled every step_s from t = 0: (t, d)."""
    d = distance_3d(traj, fid, lid)
    ts = np.arange(0.0, traj.t[-1] + 1e-9, step_s)
    return ts, np.interp(ts, traj.t, d)


def resample(traj, step_s=1.0):
    """Trajectories at t = 0, step_s, ... (linear interpolation; yaw unwrapped first)."""
    ts = np.arange(0.0, traj.t[-1] + 1e-9, step_s)
    xyz = {i: np.stack([np.interp(ts, traj.t, traj.xyz[i][:, k]) for k in range(3)], axis=1)
           for i in traj.ids}
    yaw = {i: np.angle(np.exp(1j * np.interp(ts, traj.t, np.unwrap(traj.yaw[i]))))
           for i in traj.ids}
    return Trajectories(ts, xyz, yaw)
