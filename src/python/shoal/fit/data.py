"""shoal-fit's inputs: the tracks CSV, the fin commands (CSV or the robot's LCM log), checked.

Every problem with them is an InputError whose message names the file and the line (or the
log's message) and says what to do; the command line prints it and exits 2.
"""

import csv
import dataclasses
import math
import warnings

import numpy as np

TRACK_COLUMNS = ('t_s', 'robot', 'x_m', 'y_m', 'z_m', 'yaw_rad')
TRACK_REQUIRED = ('t_s', 'robot', 'x_m', 'y_m')
FIN_COLUMNS = ('t_s', 'robot', 'caudal_hz', 'pectoral_left_hz', 'pectoral_right_hz',
               'dorsal_hz')

# A Bluebot swims at about 0.1-0.2 m/s: tracks moving faster than this over half a second are
# in the wrong unit (millimetres) or are a tracker's mix-up.
MAX_SPEED_MPS = 1.0
SPEED_SPAN_S = 0.5
# Outside the tank by more than this: not the tank frame.
TANK_SLACK_M = 0.05
# The log's magic number (LCM's event sync word), to tell a log from a CSV file.
_LCM_SYNC = b'\xed\xa1\xda\x01'


class InputError(Exception):
    """Bad input: the message names the file and the line."""


@dataclasses.dataclass
class Track:
    """One robot's tracked samples, in time order (z and yaw NaN where the file leaves them
    empty); line[i] is the file's line of sample i."""
    robot: int
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    yaw: np.ndarray
    line: np.ndarray


@dataclasses.dataclass
class Fins:
    """One robot's fin commands (n, 4: caudal, pectoral left, pectoral right, dorsal, Hz), each
    in force from its time to the next, and the depth sensor's readings when the log has them."""
    robot: int
    t: np.ndarray
    hz: np.ndarray
    where: list            # "FILE:LINE" (or "FILE: message N") of each command
    depth_t: np.ndarray = None
    depth_m: np.ndarray = None


def _number(text, file, line, column, allow_empty):
    text = text.strip()
    if text == '':
        if allow_empty:
            return math.nan
        raise InputError('%s:%d: %s is empty: every row needs a number there' % (file, line, column))
    try:
        v = float(text)
    except ValueError:
        raise InputError('%s:%d: %s = %r is not a number' % (file, line, column, text)) from None
    if not math.isfinite(v):
        raise InputError('%s:%d: %s = %s: must be a finite number (leave z_m or yaw_rad empty '
                         'where there is no value)' % (file, line, column, text))
    return v


def _robot_id(text, file, line):
    try:
        v = float(text.strip())
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and v == int(v) and v >= 0):
        raise InputError('%s:%d: robot = %r: must be a robot id (0, 1, ...)' % (file, line, text))
    return int(v)


def _rows(path, columns, required, what):
    """(header, [(line, row)]) of a CSV file; '#' lines and blank lines are skipped."""
    try:
        f = open(path, newline='')
    except OSError as e:
        raise InputError('%s: cannot read the %s: %s' % (path, what, e.strerror)) from None
    with f:
        reader = csv.reader(f)
        header, rows = None, []
        for fields in reader:
            line = reader.line_num
            if not fields or all(not s.strip() for s in fields) or fields[0].lstrip().startswith('#'):
                continue
            if header is None:
                header = [s.strip() for s in fields]
                unknown = [c for c in header if c not in columns]
                if unknown:
                    raise InputError('%s:%d: unknown column %s: the %s have the columns %s' % (
                        path, line, ', '.join(unknown), what, ','.join(columns)))
                missing = [c for c in required if c not in header]
                if missing:
                    raise InputError('%s:%d: missing column %s: the %s need the header %s' % (
                        path, line, ', '.join(missing), what, ','.join(columns)))
                if len(set(header)) != len(header):
                    raise InputError('%s:%d: a column appears twice' % (path, line))
                continue
            if len(fields) != len(header):
                raise InputError('%s:%d: %d fields where the header has %d' % (
                    path, line, len(fields), len(header)))
            rows.append((line, dict(zip(header, fields))))
    if header is None:
        raise InputError('%s: empty: the %s need the header %s and rows' % (path, what,
                                                                           ','.join(columns)))
    if not rows:
        raise InputError('%s: no rows after the header' % path)
    return header, rows


def read_tracks(path):
    """{robot: Track} from a tracks CSV (t_s,robot,x_m,y_m[,z_m][,yaw_rad])."""
    _, rows = _rows(path, TRACK_COLUMNS, TRACK_REQUIRED, 'tracks')
    per = {}
    for line, r in rows:
        robot = _robot_id(r['robot'], path, line)
        vals = (_number(r['t_s'], path, line, 't_s', False),
                _number(r['x_m'], path, line, 'x_m', False),
                _number(r['y_m'], path, line, 'y_m', False),
                _number(r.get('z_m', ''), path, line, 'z_m', True),
                _number(r.get('yaw_rad', ''), path, line, 'yaw_rad', True))
        per.setdefault(robot, []).append((line,) + vals)
    tracks = {}
    for robot, rs in per.items():
        a = np.array(rs, dtype=float)
        line = a[:, 0].astype(int)
        t = a[:, 1]
        bad = np.nonzero(np.diff(t) <= 0)[0]
        if bad.size:
            i = bad[0]
            raise InputError('%s:%d: robot %d at t_s = %g, after t_s = %g on line %d: times must '
                             'increase (sort the file by time)' % (path, line[i + 1], robot,
                                                                  t[i + 1], t[i], line[i]))
        tracks[robot] = Track(robot, t, a[:, 2], a[:, 3], a[:, 4], a[:, 5], line)
    return tracks


def _is_log(path):
    try:
        with open(path, 'rb') as f:
            return f.read(4) == _LCM_SYNC
    except OSError as e:
        raise InputError('%s: cannot read the fins: %s' % (path, e.strerror)) from None


def read_fins(path):
    """{robot: Fins} from a fins CSV or from an LCM log of the robot's bus."""
    return _read_fins_log(path) if _is_log(path) else _read_fins_csv(path)


def _check_fins(path, robot, t, hz, where):
    bad = np.nonzero(np.diff(t) < 0)[0]
    if bad.size:
        i = bad[0]
        raise InputError('%s: robot %d at t_s = %g, after t_s = %g (%s): fin commands must be in '
                         'time order' % (where[i + 1], robot, t[i + 1], t[i], where[i]))
    neg = np.nonzero((hz < 0).any(axis=1))[0]
    if neg.size:
        raise InputError('%s: a negative frequency: fin commands are in Hz, >= 0' % where[neg[0]])


def _read_fins_csv(path):
    _, rows = _rows(path, FIN_COLUMNS, FIN_COLUMNS, 'fins')
    per = {}
    for line, r in rows:
        robot = _robot_id(r['robot'], path, line)
        vals = [_number(r[c], path, line, c, False) for c in FIN_COLUMNS if c != 'robot']
        per.setdefault(robot, []).append((line, vals))
    fins = {}
    for robot, rs in per.items():
        t = np.array([v[0] for _, v in rs])
        hz = np.array([v[1:] for _, v in rs]).reshape(-1, 4)
        where = ['%s:%d' % (path, line) for line, _ in rs]
        _check_fins(path, robot, t, hz, where)
        fins[robot] = Fins(robot, t, hz, where)
    return fins


def _read_fins_log(path):
    import shoal.log
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter('always')
            log = shoal.log.read(path)
    except (OSError, ValueError) as e:
        raise InputError('%s: cannot read the log: %s' % (path, e)) from None
    for w in caught:
        print('shoal-fit: warning: %s' % w.message)
    f, d = log.fins, log.depth
    fins = {}
    for robot in sorted(set(int(r) for r in f.robot)):
        sel = np.nonzero(f.robot == robot)[0]
        t = np.asarray(f.time_s[sel], dtype=float)
        hz = np.stack([f.caudal_hz[sel], f.pectoral_left_hz[sel], f.pectoral_right_hz[sel],
                       f.dorsal_hz[sel]], axis=1).astype(float)
        where = ['%s: SHOAL_R%d_FINS message %d' % (path, robot, k + 1) for k in range(len(sel))]
        nan = np.nonzero(~np.isfinite(hz).all(axis=1))[0]
        if nan.size:
            raise InputError('%s: a frequency is NaN' % where[nan[0]])
        _check_fins(path, robot, t, hz, where)
        ds = np.nonzero(d.robot == robot)[0]
        dt_, dm = np.asarray(d.time_s[ds], float), np.asarray(d.depth_m[ds], float)
        ok = np.isfinite(dm)
        fins[robot] = Fins(robot, t, hz, where, dt_[ok], dm[ok])
    if not fins:
        raise InputError('%s: the log holds no fin commands (no SHOAL_R<id>_FINS messages)' % path)
    return fins


def check_motion(path, track, tank):
    """Speeds a Bluebot cannot swim (millimetres by mistake) and positions outside the tank."""
    t, p = track.t, np.stack([track.x, track.y], axis=1)
    j = np.searchsorted(t, t + SPEED_SPAN_S)
    i = np.nonzero(j < len(t))[0]
    j = j[i]
    dt = t[j] - t[i]
    near = dt <= 4 * SPEED_SPAN_S  # not across a gap
    i, j, dt = i[near], j[near], dt[near]
    dist = np.hypot(*(p[j] - p[i]).T)
    speed = dist / dt
    fast = np.nonzero(speed > MAX_SPEED_MPS)[0]
    if fast.size:
        k = fast[0]
        median = float(np.median(speed))
        hint = ('every position looks like millimetres: the tracks must be in metres'
                if median > MAX_SPEED_MPS else 'a tracker error (two robots swapped?)')
        raise InputError(
            '%s:%d: robot %d moves %.3g m in %.3g s since line %d (%.3g m/s; a Bluebot swims '
            'at most about 0.2 m/s): %s' % (path, track.line[j[k]], track.robot, dist[k], dt[k],
                                            track.line[i[k]], speed[k], hint))
    if tank['type'] == 'box':
        out = ((np.abs(track.x) > 0.5 * tank['length_m'] + TANK_SLACK_M) |
               (np.abs(track.y) > 0.5 * tank['width_m'] + TANK_SLACK_M))
        shape = 'box %g m x %g m' % (tank['length_m'], tank['width_m'])
    else:
        out = np.hypot(track.x, track.y) > 0.5 * tank['diameter_m'] + TANK_SLACK_M
        shape = 'cylinder %g m across' % tank['diameter_m']
    k = np.nonzero(out)[0]
    if k.size:
        raise InputError('%s:%d: robot %d at (%g, %g) m is outside the scenario\'s tank (%s, '
                         'centred on the origin): the tracks must be in the tank frame, metres' % (
                             path, track.line[k[0]], track.robot, track.x[k[0]], track.y[k[0]],
                             shape))
    z = track.z
    k = np.nonzero(np.isfinite(z) & ((z < -TANK_SLACK_M) | (z > tank['depth_m'] + TANK_SLACK_M)))[0]
    if k.size:
        raise InputError('%s:%d: robot %d at depth z_m = %g m is outside the tank (0 to %g m, z '
                         'down from the surface)' % (path, track.line[k[0]], track.robot, z[k[0]],
                                                     tank['depth_m']))
    yaw = track.yaw
    k = np.nonzero(np.isfinite(yaw) & (np.abs(yaw) > 4 * math.pi))[0]
    if k.size:
        raise InputError('%s:%d: yaw_rad = %g: in radians, please' % (path, track.line[k[0]],
                                                                      yaw[k[0]]))


def wall_distance(track, tank):
    """Each sample's horizontal distance to the tank's wall, m."""
    if tank['type'] == 'box':
        return np.minimum(0.5 * tank['length_m'] - np.abs(track.x),
                          0.5 * tank['width_m'] - np.abs(track.y))
    return 0.5 * tank['diameter_m'] - np.hypot(track.x, track.y)


def check_gaps(path, track, segment_s):
    """A gap in a robot's tracks longer than a segment leaves nothing to carry a fit across it."""
    dt = np.diff(track.t)
    k = np.nonzero(dt > segment_s)[0]
    if k.size:
        i = k[0]
        raise InputError('%s:%d: robot %d has no samples for %.3g s since line %d (t_s = %g): a '
                         'gap longer than a segment (%g s); cut the file there into two runs or '
                         'raise --segment-s' % (path, track.line[i + 1], track.robot, dt[i],
                                                track.line[i], track.t[i], segment_s))
