"""Tracks cut into segments, each simulated from its own initial state, and the noise of the
measurements estimated from the data themselves.

A segment is a stretch of one robot's tracks, some 25 s long, with no gap over SPLIT_GAP_S in
it: long enough that the fin forces and drag shape its path, short enough that a wrong start
(the tracker gives no velocity, no yaw rate and often no yaw) does not carry far.
"""

import dataclasses
import math

import numpy as np

SPLIT_GAP_S = 1.0      # a gap longer than this starts a new segment
MIN_SEGMENT_S = 3.0    # shorter stretches are too short to fit a start to
MIN_SAMPLES = 10
# The initial state's layout, as shoal.sim.Replay takes it.
STATE = ('x_m', 'y_m', 'z_m', 'yaw_rad', 'vx_mps', 'vy_mps', 'vz_mps', 'yaw_rate_rps')


@dataclasses.dataclass
class Segment:
    index: int
    robot: int
    t0: float             # its start: its first position sample
    t1: float
    t_xy: np.ndarray      # position samples
    xy: np.ndarray        # (n, 2)
    t_z: np.ndarray       # depth samples (tracks' z_m, or the log's depth)
    z: np.ndarray
    t_yaw: np.ndarray     # yaw samples (a two-marker tracker)
    yaw: np.ndarray
    fin_t: np.ndarray     # the commands in force from t0 to t1 (the first at or before t0)
    fins: np.ndarray      # (m, 4) Hz
    sample_t: np.ndarray = None   # union of the sample times, increasing
    ixy: np.ndarray = None        # where in sample_t each position sample is
    iz: np.ndarray = None
    iyaw: np.ndarray = None
    lines: tuple = (0, 0)         # the tracks file's first and last line
    free: np.ndarray = None       # the start's components fitted (indices into STATE)

    def __post_init__(self):
        self.sample_t = np.unique(np.concatenate([self.t_xy, self.t_z, self.t_yaw]))
        self.ixy = np.searchsorted(self.sample_t, self.t_xy)
        self.iz = np.searchsorted(self.sample_t, self.t_z)
        self.iyaw = np.searchsorted(self.sample_t, self.t_yaw)

    def window(self, ta, tb, index):
        """The samples from ta to tb (inclusive), simulated from ta: a segment of its own."""
        kx = (self.t_xy >= ta) & (self.t_xy <= tb)
        kz = (self.t_z >= ta) & (self.t_z <= tb)
        ky = (self.t_yaw >= ta) & (self.t_yaw <= tb)
        k0 = max(0, int(np.searchsorted(self.fin_t, ta, side='right')) - 1)
        k1 = int(np.searchsorted(self.fin_t, tb, side='right'))
        return Segment(index=index, robot=self.robot, t0=ta, t1=tb, t_xy=self.t_xy[kx],
                       xy=self.xy[kx], t_z=self.t_z[kz], z=self.z[kz], t_yaw=self.t_yaw[ky],
                       yaw=self.yaw[ky], fin_t=self.fin_t[k0:k1], fins=self.fins[k0:k1],
                       lines=self.lines, free=self.free)

    def windows(self, length_s, first_index):
        """The segment cut into near-equal windows of about length_s, at its position samples
        (the first starts where the segment does)."""
        n = max(1, int(round((self.t1 - self.t0) / length_s)))
        edges = np.searchsorted(self.t_xy, self.t0 + (self.t1 - self.t0) * np.arange(1, n) / n)
        starts = [0] + list(edges)
        ends = list(edges - 1) + [len(self.t_xy) - 1]
        return [self.window(self.t_xy[a], self.t_xy[b], first_index + k)
                for k, (a, b) in enumerate(zip(starts, ends))]

    @property
    def residual_count(self):  # and the start's yaw-rate prior
        return 2 * len(self.t_xy) + len(self.t_z) + len(self.t_yaw) + 1


def _split(t, segment_s):
    """[(i0, i1)] index ranges (i1 exclusive): split at gaps, then into near-equal pieces."""
    cuts = [0] + list(np.nonzero(np.diff(t) > SPLIT_GAP_S)[0] + 1) + [len(t)]
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        span = t[b - 1] - t[a]
        if span < MIN_SEGMENT_S or b - a < MIN_SAMPLES:
            continue
        n = max(1, int(round(span / segment_s)))
        edges = np.searchsorted(t[a:b], t[a] + span * np.arange(1, n) / n) + a
        bounds = [a] + list(edges) + [b]
        out.extend(zip(bounds[:-1], bounds[1:]))
    return out


def cut(tracks, fins, segment_s):
    """Segments of every robot in `tracks` ({robot: Track}) with its fins ({robot: Fins});
    depth from the tracks' z_m where it has any, else from the log's depth readings."""
    segs = []
    for robot in sorted(tracks):
        tr, fn = tracks[robot], fins[robot]
        has_z = np.isfinite(tr.z)
        if has_z.any():
            zt, zv = tr.t[has_z], tr.z[has_z]
        elif fn.depth_t is not None and len(fn.depth_t):
            zt, zv = fn.depth_t, fn.depth_m
        else:
            zt, zv = np.zeros(0), np.zeros(0)
        has_yaw = np.isfinite(tr.yaw)
        for i0, i1 in _split(tr.t, segment_s):
            t0, t1 = tr.t[i0], tr.t[i1 - 1]
            zs = (zt >= t0) & (zt <= t1)
            ys = has_yaw[i0:i1]
            k0 = max(0, np.searchsorted(fn.t, t0, side='right') - 1)
            k1 = np.searchsorted(fn.t, t1, side='right')
            segs.append(Segment(
                index=len(segs), robot=robot, t0=t0, t1=t1, t_xy=tr.t[i0:i1],
                xy=np.stack([tr.x[i0:i1], tr.y[i0:i1]], axis=1), t_z=zt[zs], z=zv[zs],
                t_yaw=tr.t[i0:i1][ys], yaw=tr.yaw[i0:i1][ys], fin_t=fn.t[k0:k1],
                fins=fn.hz[k0:k1], lines=(int(tr.line[i0]), int(tr.line[i1 - 1]))))
    return segs


def interpolation_noise(t, v, wrap=False, max_gap_s=SPLIT_GAP_S):
    """The standard deviation of white noise on samples v(t) of a smooth signal: each sample
    against the straight line through its neighbours (the motion's curvature adds well under a
    millimetre at 5-10 Hz), scaled by that residual's own variance factor, median-based so that
    outliers and manoeuvres do not count. None with too few samples."""
    t, v = np.asarray(t, float), np.asarray(v, float)
    if len(t) < 8:
        return None
    t0, t1, t2 = t[:-2], t[1:-1], t[2:]
    ok = (t2 - t0) <= 2 * max_gap_s
    w = (t2 - t1) / (t2 - t0)
    d = v[1:-1] - (w * v[:-2] + (1 - w) * v[2:])
    if wrap:
        d = (d + math.pi) % (2 * math.pi) - math.pi
    factor = np.sqrt(1 + w ** 2 + (1 - w) ** 2)
    r = (d / factor)[ok]
    if len(r) < 8:
        return None
    return float(1.4826 * np.median(np.abs(r - np.median(r))))


def initial_guess(seg, tank_depth_m, default_z_m):
    """A start state from the first seconds of samples: position and velocity from a quadratic
    through the first 2 s, yaw from the motion's direction (None when the robot barely moves:
    the caller tries several), no yaw rate, depth from the first depth samples."""
    n = max(3, int(np.searchsorted(seg.t_xy, seg.t0 + 2.0)))
    tt = seg.t_xy[:n] - seg.t0
    deg = 2 if n >= 6 else 1
    px = np.polyfit(tt, seg.xy[:n, 0], deg)
    py = np.polyfit(tt, seg.xy[:n, 1], deg)
    x0, y0 = np.polyval(px, 0.0), np.polyval(py, 0.0)
    vx, vy = np.polyval(np.polyder(px), 0.0), np.polyval(np.polyder(py), 0.0)
    if len(seg.t_z) >= 3 and seg.t_z[0] - seg.t0 < 2.0:
        m = max(3, int(np.searchsorted(seg.t_z, seg.t0 + 2.0)))
        pz = np.polyfit(seg.t_z[:m] - seg.t0, seg.z[:m], 1)
        z0, vz = np.polyval(pz, 0.0), pz[0]
    elif len(seg.t_z):
        z0, vz = seg.z[0], 0.0
    else:
        z0, vz = default_z_m, 0.0
    z0 = float(np.clip(z0, 0.0, tank_depth_m))
    yaw = None
    if len(seg.t_yaw) and seg.t_yaw[0] - seg.t0 < 1.0:
        yaw = float(seg.yaw[0])
    elif math.hypot(vx, vy) > 0.02:
        yaw = math.atan2(vy, vx)
    return np.array([x0, y0, z0, 0.0 if yaw is None else yaw, vx, vy, vz, 0.0]), yaw is not None


def at_surface(seg, noise_m, span_s=2.0):
    """True when the depth samples of the segment's first span_s say the robot floats at the
    surface (LED1 at z = 0): their mean within two standard errors and 2 mm of 0."""
    k = seg.t_z <= seg.t0 + span_s
    if k.sum() < 3:
        return False
    z = seg.z[k]
    return bool(abs(np.mean(z)) < 2 * noise_m / math.sqrt(len(z)) + 0.002)
