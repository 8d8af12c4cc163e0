"""shoal.log: a run's LCM log as numpy arrays, the tables of `shoal-log csv` without the CSV.

    import shoal.log
    log = shoal.log.read('run.lcmlog')
    r1 = log.truth[log.truth.robot == 1]
    r1.time_s, r1.x_m, r1.y_m           # the follower's track
    log.info.scenario, log.info.seed    # what ran

`read` returns a `Log`. Its tables are numpy record arrays (`log.truth.x_m` or
`log.truth['x_m']`; `pandas.DataFrame(log.truth)` works too), one row per row of the CSV file of
the same name, in log order, with the same figures and units. Every table starts with

    utime   int64    simulation microseconds (the CSV's utime)
    time_s  float64  utime in seconds
    tick    int64    perception tick (-1 on hardware)
    robot   int32    robot id (the CSV's id)

and goes on with

    truth      (SHOAL_TRUTH, one row per robot and tick; world frame: origin at the tank centre
               on the surface, z down) x_m, y_m, z_m, yaw_rad, vx_mps, vy_mps, vz_mps,
               yaw_rate_rps (float64), leds_on (bool)
    fins       (SHOAL_R<id>_FINS, one row per command) caudal_hz, pectoral_left_hz,
               pectoral_right_hz, dorsal_hz (float64)
    depth      (SHOAL_R<id>_DEPTH) depth_m (float64, positive down)
    estimates  (SHOAL_R<id>_LEADER, one row per leader seen, nearest first, or one row with
               rank -1 for a cycle that saw none) seen (bool; False in a rank -1 row),
               num_blobs (int16, the cycle's), rank (int16), bearing_rad, pitch_rad, distance_m,
               heading_rad, x_m, y_m, z_m (float64, the leader's LED1 in the observer's robot
               frame; NaN in a rank -1 row), distance_valid, heading_valid (bool),
               leader_num_blobs (int16, blobs this leader was parsed from; 0 in a rank -1 row;
               not in the CSV)

With `images=True` (off by default: a rendered run's frames are most of its log), `log.images`
has one row per camera frame (SHOAL_R<id>_CAM_LEFT and _CAM_RIGHT): the four columns above,
camera (int8: 0 left, 1 right) and pixels, uint8 (height, width) as the camera delivers it (the
upright view turned by 180 degrees: `numpy.rot90(pixels, 2)` is upright), so that
`log.images.pixels` is an (N, height, width) array. Frames of differing sizes (never in one of
shoal's runs: one robot model per run) make pixels an object column of 2-D arrays instead.

A message that is not the type of its channel, is malformed, or is on a channel shoal does not
use is skipped and counted in `log.dropped` (channel -> count); `log.channels` counts every
message read. A log cut short or corrupt part way is read up to that point, as `shoal-log`
does: `log.error` and `log.error_offset` say what and where, and a `CutLogWarning` is issued.
A file that is missing, or is no LCM log, raises (`OSError`, `LogError`) naming it.
"""

import dataclasses
import io
import os
import struct
import warnings

import lcm
import numpy as np

from shoal.depth_t import depth_t
from shoal.fin_cmd_t import fin_cmd_t
from shoal.hello_t import hello_t
from shoal.image_t import image_t
from shoal.leader_estimate_t import leader_estimate_t
from shoal.led_rays_t import led_rays_t
from shoal.run_info_t import run_info_t
from shoal.run_summary_t import run_summary_t
from shoal.shm_images_t import shm_images_t
from shoal.tick_t import tick_t
from shoal.truth_t import truth_t
from shoal.vision_blobs_t import vision_blobs_t
from shoal import protocol

__all__ = ['read', 'Log', 'RunInfo', 'RunSummary', 'LogError', 'CutLogWarning']

_KEY = [('utime', '<i8'), ('time_s', '<f8'), ('tick', '<i8'), ('robot', '<i4')]
TRUTH_DTYPE = np.dtype(_KEY + [(n, '<f8') for n in (
    'x_m', 'y_m', 'z_m', 'yaw_rad', 'vx_mps', 'vy_mps', 'vz_mps', 'yaw_rate_rps')] +
    [('leds_on', '?')])
FINS_DTYPE = np.dtype(_KEY + [(n, '<f8') for n in (
    'caudal_hz', 'pectoral_left_hz', 'pectoral_right_hz', 'dorsal_hz')])
DEPTH_DTYPE = np.dtype(_KEY + [('depth_m', '<f8')])
ESTIMATES_DTYPE = np.dtype(
    _KEY + [('seen', '?'), ('num_blobs', '<i2'), ('rank', '<i2')] +
    [(n, '<f8') for n in ('bearing_rad', 'pitch_rad', 'distance_m', 'heading_rad',
                          'x_m', 'y_m', 'z_m')] +
    [('distance_valid', '?'), ('heading_valid', '?'), ('leader_num_blobs', '<i2')])

# The LCM log format, and the limits shoal's own reader (src/analysis/logfile.cc) holds an event
# to: where that reader stops, this one stops too, so the tables have shoal-log's rows.
_SYNC = 0xEDA1DA01
_HEADER = struct.Struct('>IqqII')  # sync, event number, timestamp, channel bytes, data bytes
_MAX_CHANNEL = 256
_MAX_DATA = 64 << 20

# The message type of each per-robot kind, and of each fixed channel.
_KIND_TYPES = {
    protocol.CAM_LEFT: image_t, protocol.CAM_RIGHT: image_t, protocol.CAMS_SHM: shm_images_t,
    protocol.LED_RAYS: led_rays_t, protocol.DEPTH: depth_t, protocol.LEADER: leader_estimate_t,
    protocol.BLOBS: vision_blobs_t, protocol.FINS: fin_cmd_t,
}
_CHANNEL_TYPES = {
    protocol.TRUTH: truth_t, protocol.TICK: tick_t, protocol.HELLO: hello_t,
    protocol.RUN_INFO: run_info_t, protocol.RUN_SUMMARY: run_summary_t,
}


class LogError(ValueError):
    """The file is no LCM log: not one event of it can be read."""


class CutLogWarning(UserWarning):
    """The log ends in a broken event (a run cut short, or a corrupt file): what came before it
    is used."""


@dataclasses.dataclass(frozen=True)
class RunInfo:
    """The run's SHOAL_RUN_INFO: what ran, with the full text of its scenario and robot model."""
    scenario: str            # the scenario's name
    seed: int
    version: str             # shoal version that produced the run
    mode: str                # "lockstep", "realtime" or "in-process"
    perception: str          # "rendered" or "analytic"
    run_id: str
    scenario_path: str
    scenario_yaml: str
    robot_model_yaml: str
    utime: int


@dataclasses.dataclass(frozen=True)
class RunSummary:
    """The simulator's SHOAL_RUN_SUMMARY, sent once after the final tick. wall_time_s and
    real_time_factor are wall-clock figures: they differ between identical runs."""
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float
    ticks: int
    sent: int
    received: int
    dropped: int
    late: int
    missing: int
    clamped: int
    interrupted: bool
    events: tuple            # timeouts, rejoins, failures, in order
    failed: tuple            # processes that stopped answering
    final_hash: int          # of the final physical state, as an unsigned 64-bit number
    run_id: str
    utime: int


class Log:
    """What `read` found in one log; see the module's documentation for the tables."""

    def __init__(self, path):
        self.path = path
        self.truth = self.fins = self.depth = self.estimates = None
        self.images = None         # a table with images=True, else None
        self.info = None           # RunInfo, or None when the log holds none
        self.summary = None        # RunSummary, or None when the log holds none
        self.channels = {}         # channel -> messages read
        self.dropped = {}          # channel -> messages skipped (foreign or malformed)
        self.error = None          # why the log could not be read to its end, or None
        self.error_offset = None   # byte offset of that broken event

    @property
    def complete(self):
        return self.error is None

    def __repr__(self):
        tables = ', '.join('%s=%d' % (n, len(getattr(self, n))) for n in
                           ('truth', 'fins', 'depth', 'estimates'))
        if self.images is not None:
            tables += ', images=%d' % len(self.images)
        return '<shoal.log.Log %s: %s, %d dropped%s>' % (
            os.fspath(self.path), tables, sum(self.dropped.values()),
            '' if self.complete else ', cut at byte %d' % self.error_offset)


class _ExactBytes(io.BytesIO):
    """A buffer whose reads come up short only by raising: lcm-gen's Python reads strings and
    byte arrays without checking their length, shoal's C++ decoding refuses them."""

    def read(self, n=-1):
        b = super().read(n)
        if n is not None and 0 <= n != len(b):
            raise EOFError
        return b


def _decode(cls, data, exact=False):
    """The message of type cls that `data` holds, all of it, or None: as shoal's decode_event,
    which refuses a wrong fingerprint, a short message and bytes left over."""
    if data[:8] != cls._get_packed_fingerprint():
        return None
    buf = _ExactBytes(data) if exact else io.BytesIO(data)
    buf.seek(8)
    try:
        m = cls._decode_one(buf)
    except (struct.error, ValueError, EOFError):
        return None
    return m if buf.tell() == len(data) else None


class _Events:
    """(channel, data) of each event in log order. LCM's EventLog reads them; where it skips
    bytes to find the next event, or stops before the end, the rest is read here with shoal's
    rules, which stop at the first broken event and say why (`error`, `error_offset`)."""

    def __init__(self, path, f):
        self.path = path
        self.f = f
        self.size = os.fstat(f.fileno()).st_size
        self.error = None
        self.error_offset = None
        self.count = 0

    def __iter__(self):
        expected = 0  # where the next event must start
        if self.size:
            log = lcm.EventLog(self.path, 'r')
            try:
                while True:
                    try:
                        ev = log.read_next_event()
                        if ev is None:
                            break
                        channel, data = ev.channel, ev.data
                        chan_len = len(channel.encode('utf-8'))
                    except (OSError, ValueError):  # a channel name that is no UTF-8, say
                        break
                    end = log.tell()
                    if (end - _HEADER.size - chan_len - len(data) != expected or
                            chan_len > _MAX_CHANNEL or len(data) > _MAX_DATA):
                        break
                    self.count += 1
                    yield channel, data
                    expected = end
            finally:
                log.close()
        yield from self._read_on(expected)

    def _read_on(self, off):
        f, size = self.f, self.size
        while off < size:
            f.seek(off)
            h = f.read(_HEADER.size)
            if len(h) < _HEADER.size:
                return self._stop('truncated event header', off)
            sync, _, _, chan_len, data_len = _HEADER.unpack(h)
            if sync != _SYNC:
                return self._stop('bad sync word (not an LCM log, or corrupt)', off)
            if chan_len == 0 or chan_len > _MAX_CHANNEL or data_len > _MAX_DATA:
                return self._stop('implausible channel or data length (corrupt event header)',
                                  off)
            if size - off - _HEADER.size < chan_len + data_len:
                return self._stop('truncated event (the file ends inside it)', off)
            channel = f.read(chan_len).decode('utf-8', 'surrogateescape')
            data = f.read(data_len)
            off += _HEADER.size + chan_len + data_len
            self.count += 1
            yield channel, data

    def _stop(self, error, off):
        self.error, self.error_offset = error, off


def _robot_of(channel):
    """(robot id, kind) of a per-robot channel SHOAL_R<id>_<KIND>, else (None, None)."""
    m = protocol.ROBOT_CHANNEL.match(channel)
    return (int(m.group(1)), m.group(2)) if m else (None, None)


def _table(rows, dtype):
    a = np.array(rows, dtype=dtype) if rows else np.zeros(0, dtype)
    a['time_s'] = a['utime'] / 1e6
    return a.view(np.recarray)


def _image_table(rows):
    shapes = {p.shape for *_, p in rows}
    if len(shapes) == 1:
        (shape,) = shapes
        dtype = np.dtype(_KEY + [('camera', 'i1'), ('pixels', 'u1', shape)])
    else:
        dtype = np.dtype(_KEY + [('camera', 'i1'), ('pixels', 'O')])
    a = np.zeros(len(rows), dtype)
    pixels = a['pixels']
    for i, (utime, tick, robot, camera, frame) in enumerate(rows):
        a['utime'][i], a['tick'][i], a['robot'][i], a['camera'][i] = utime, tick, robot, camera
        pixels[i] = frame  # the one copy of each frame
    a['time_s'] = a['utime'] / 1e6
    return a.view(np.recarray)


def read(path, images=False):
    """Reads the LCM log at `path` (one of shoal-sim's or shoal-run's logs: one file holds every
    bus of the run) into a `Log`. images: False, True, or the robot ids whose camera frames to
    keep. Raises OSError for a file that cannot be opened and LogError for one that is no LCM
    log; warns (CutLogWarning) for a log that breaks part way, and uses what comes before."""
    if images is True or images is False:
        want_images = images
        image_robots = None
    else:
        want_images = True
        image_robots = {int(i) for i in images}
    truth, fins, depth, est, imgs = [], [], [], [], []
    out = Log(path)
    channels, dropped = out.channels, out.dropped
    kinds = {}  # channel -> what to do with it, decided once per channel
    nan = float('nan')

    def kind_of(channel):
        # The same channel tests as shoal-log csv (src/analysis/tools.cc): the rows are its rows.
        if channel == protocol.TRUTH:
            return 'truth'
        if channel == protocol.RUN_INFO:
            return 'info'
        if channel == protocol.RUN_SUMMARY:
            return 'summary'
        for suffix in (protocol.FINS, protocol.DEPTH, protocol.LEADER):
            if channel.endswith('_' + suffix):
                return suffix
        robot, kind = _robot_of(channel)
        if kind in (protocol.CAM_LEFT, protocol.CAM_RIGHT) and want_images and (
                image_robots is None or robot in image_robots):
            return 'image'
        cls = _KIND_TYPES.get(kind) or _CHANNEL_TYPES.get(channel)
        # Read no further than the type: a frame's pixels are not looked at unless asked for.
        return cls._get_packed_fingerprint() if cls else 'foreign'

    with open(path, 'rb') as f:  # OSError naming the file: missing, a folder, unreadable
        head = f.read(4)
        if head and (len(head) < 4 or int.from_bytes(head, 'big') != _SYNC):
            raise LogError('%s: not an LCM log (it does not start with an LCM event)'
                           % os.fspath(path))
        events = _Events(path, f)
        for channel, data in events:
            channels[channel] = channels.get(channel, 0) + 1
            kind = kinds.get(channel)
            if kind is None:
                kind = kinds[channel] = kind_of(channel)
            ok = True
            if kind == 'truth':
                t = _decode(truth_t, data)
                ok = t is not None and t.num_robots == len(t.robots)
                if ok:
                    u, k = t.utime, t.tick
                    for r in t.robots:
                        p, v = r.position, r.velocity
                        truth.append((u, 0.0, k, r.id, p[0], p[1], p[2], r.yaw, v[0], v[1],
                                      v[2], r.yaw_rate, r.leds_on))
            elif kind == protocol.FINS:
                m = _decode(fin_cmd_t, data)
                ok = m is not None
                if ok:
                    fins.append((m.utime, 0.0, m.tick, m.robot_id, m.caudal_hz,
                                 m.pectoral_left_hz, m.pectoral_right_hz, m.dorsal_hz))
            elif kind == protocol.DEPTH:
                m = _decode(depth_t, data)
                ok = m is not None
                if ok:
                    depth.append((m.utime, 0.0, m.tick, m.robot_id, m.depth_m))
            elif kind == protocol.LEADER:
                m = _decode(leader_estimate_t, data)
                ok = m is not None and m.num_leaders == len(m.leaders)
                if ok and not m.leaders:
                    est.append((m.utime, 0.0, m.tick, m.robot_id, False, m.num_blobs, -1,
                                nan, nan, nan, nan, nan, nan, nan, False, False, 0))
                elif ok:
                    for i, o in enumerate(m.leaders):
                        p = o.position_m
                        est.append((m.utime, 0.0, m.tick, m.robot_id, m.seen, m.num_blobs, i,
                                    o.bearing_rad, o.pitch_rad, o.distance_m, o.heading_rad,
                                    p[0], p[1], p[2], o.distance_valid, o.heading_valid,
                                    o.num_blobs))
            elif kind == 'image':
                m = _decode(image_t, data, exact=True)
                ok = (m is not None and m.pixel_format == image_t.FORMAT_GRAY8 and
                      m.width > 0 and m.height > 0 and m.size == m.width * m.height)
                if ok:
                    pixels = np.frombuffer(m.data, np.uint8).reshape(m.height, m.width)
                    imgs.append((m.utime, m.tick, m.robot_id, m.camera, pixels))
            elif kind == 'info':
                m = _decode(run_info_t, data, exact=True)
                ok = m is not None
                if ok and out.info is None:  # the first, as shoal-log's scenario_from_log
                    out.info = RunInfo(
                        scenario=m.scenario_name, seed=m.seed, version=m.version, mode=m.mode,
                        perception=m.perception, run_id=m.run_id, scenario_path=m.scenario_path,
                        scenario_yaml=m.scenario_yaml, robot_model_yaml=m.robot_model_yaml,
                        utime=m.utime)
            elif kind == 'summary':
                m = _decode(run_summary_t, data, exact=True)
                ok = (m is not None and m.num_events == len(m.events) and
                      m.num_failed == len(m.failed))
                if ok:
                    out.summary = RunSummary(
                        sim_time_s=m.sim_time_s, wall_time_s=m.wall_time_s,
                        real_time_factor=m.real_time_factor, ticks=m.ticks, sent=m.sent,
                        received=m.received, dropped=m.dropped, late=m.late, missing=m.missing,
                        clamped=m.clamped, interrupted=m.interrupted, events=tuple(m.events),
                        failed=tuple(m.failed), final_hash=m.final_hash & (2**64 - 1),
                        run_id=m.run_id, utime=m.utime)
            elif kind == 'foreign':
                ok = False
            else:  # a channel of shoal's that no table holds: its type is all that is checked
                ok = data[:8] == kind
            if not ok:
                dropped[channel] = dropped.get(channel, 0) + 1
        if events.error is not None:
            if events.error_offset == 0:
                raise LogError('%s: not an LCM log: %s at byte offset 0'
                               % (os.fspath(path), events.error))
            out.error, out.error_offset = events.error, events.error_offset
            warnings.warn('%s: %s at byte offset %d; using the %d events before it'
                          % (os.fspath(path), events.error, events.error_offset, events.count),
                          CutLogWarning, stacklevel=2)

    out.truth = _table(truth, TRUTH_DTYPE)
    out.fins = _table(fins, FINS_DTYPE)
    out.depth = _table(depth, DEPTH_DTYPE)
    out.estimates = _table(est, ESTIMATES_DTYPE)
    if want_images:
        out.images = _image_table(imgs)
    return out
