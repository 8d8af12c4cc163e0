#!/usr/bin/env python3
"""shoal's controller in plain Python: the paper's follower (zones or tanh) and the open-loop
leader, a line-by-line port of the C++ core (src/controller/controller.cc) with its parameter
loading (src/controller/params.cc; the keys are documented at the top of
src/controller/shoal/controller/controller.h).

Standard library and PyYAML only. The floating-point operations are those of the C++, in the same
order (Python floats are IEEE doubles; math.atan2, tanh, asin, sin, cos and fmod call the C
library's functions, as the C++ does), so a Python robot gives the C++ robot's fin commands bit for
bit: test/byo/controller_parity.py replays simulator logs through it. Eigen's norm() is
sqrt(x*x + y*y (+ z*z)), written out here; std::hypot is the C library's hypot, called through
ctypes (Python's own math.hypot rounds differently in about 0.3 % of cases), with math.hypot as
the fallback where no C library can be loaded.

Run it in a robot's place (shoal-run or by hand, the SHOAL_* variables set by the simulator):

    python3 examples/python/follower.py [--robot N --scenario FILE ...]

or use the core directly:

    ctrl = load_controller('config/scenarios/5_1_inside_zones.yaml', 1)
    caudal, pectoral_left, pectoral_right, dorsal = ctrl.step(inputs)
"""

import ctypes
import ctypes.util
import math
import os
import sys

import yaml

# ---------------------------------------------------------------------------------------------
# Numerics, as in src/common/shoal/frames.h and the C++ standard library.

K_PI = 3.14159265358979323846  # the same double as math.pi
INF = float('inf')


def deg2rad(d):
    return d * K_PI / 180.0


def rad2deg(r):
    return r * 180.0 / K_PI


def wrap_angle(a):
    """Wraps an angle to (-pi, pi] (frames.h)."""
    a = math.fmod(a + K_PI, 2.0 * K_PI)
    if a <= 0.0:
        a += 2.0 * K_PI
    return a - K_PI


def _load_c_hypot():
    try:
        name = ctypes.util.find_library('m')
        lib = ctypes.CDLL(name) if name else ctypes.CDLL(None)
        f = lib.hypot
        f.restype = ctypes.c_double
        f.argtypes = [ctypes.c_double, ctypes.c_double]
        if f(3.0, 4.0) != 5.0:
            return math.hypot
        return f
    except (OSError, AttributeError, TypeError):
        return math.hypot


hypot = _load_c_hypot()  # std::hypot


def finite(v):
    return math.isfinite(v)


def cpp_min(a, b):  # std::min: a unless b < a
    return b if b < a else a


def cpp_max(a, b):  # std::max: a unless a < b
    return b if a < b else a


def cpp_clamp(v, lo, hi):  # std::clamp
    return lo if v < lo else (hi if hi < v else v)


def norm2(x, y):  # Eigen::Vector2d::norm()
    return math.sqrt(x * x + y * y)


def norm3(x, y, z):  # Eigen::Vector3d::norm(): (x*x + y*y) + z*z
    return math.sqrt(x * x + y * y + z * z)


# Fins (src/common/shoal/bluebot.h).
CAUDAL, PECTORAL_LEFT, PECTORAL_RIGHT, DORSAL = 0, 1, 2, 3
NUM_FINS = 4
FIN_NAMES = ('caudal', 'pectoral_left', 'pectoral_right', 'dorsal')

# ---------------------------------------------------------------------------------------------
# Configuration, as src/common/config.cc reads it: yaml-cpp keeps every scalar as text and
# converts it when asked for a type, so the YAML is composed (not constructed: `off` stays the
# word off, `1.0e9` a number) and converted here.


class ConfigError(Exception):
    """A bad scenario or robot model: FILE: KEY.PATH: problem (line N)."""


_NULLS = ('', '~', 'null', 'Null', 'NULL')


def _is_null(node):
    return (node is None or
            (isinstance(node, yaml.ScalarNode) and node.style is None and node.value in _NULLS))


def _fmt(v):
    return '%g' % v


class Range:
    def __init__(self, lo=-INF, hi=INF, lo_open=False, hi_open=False):
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open

    @staticmethod
    def positive():
        return Range(0.0, INF, True, False)

    @staticmethod
    def non_negative():
        return Range(0.0, INF)

    @staticmethod
    def closed(lo, hi):
        return Range(lo, hi)

    def contains(self, v):
        if math.isnan(v):
            return False
        if (not (v > self.lo)) if self.lo_open else (not (v >= self.lo)):
            return False
        if (not (v < self.hi)) if self.hi_open else (not (v <= self.hi)):
            return False
        return True

    def describe(self):
        has_lo, has_hi = math.isfinite(self.lo), math.isfinite(self.hi)
        if has_lo and has_hi:
            return 'in %s%s, %s%s' % ('(' if self.lo_open else '[', _fmt(self.lo), _fmt(self.hi),
                                      ')' if self.hi_open else ']')
        if has_lo:
            return '%s %s' % ('>' if self.lo_open else '>=', _fmt(self.lo))
        if has_hi:
            return '%s %s' % ('<' if self.hi_open else '<=', _fmt(self.hi))
        return 'any number'


_SPECIAL = {'.inf': INF, '.Inf': INF, '.INF': INF, '+.inf': INF, '+.Inf': INF, '+.INF': INF,
            '-.inf': -INF, '-.Inf': -INF, '-.INF': -INF,
            '.nan': float('nan'), '.NaN': float('nan'), '.NAN': float('nan')}


def _parse_double(text):
    """yaml-cpp's as<double>: a decimal number, or .inf / .nan; None when it is not one."""
    t = text.strip()
    if t in _SPECIAL:
        return _SPECIAL[t]
    if not t or '_' in t or t.lower().lstrip('+-') in ('inf', 'infinity', 'nan'):
        return None
    try:
        return float(t)
    except ValueError:
        return None


class Node:
    """A mapping in a config file, read as ConfigNode reads it; finish() rejects unread keys."""

    def __init__(self, node, file, path):
        self.node = node if node is not None else yaml.MappingNode('tag:yaml.org,2002:map', [])
        self.file = file
        self.path = path
        self.used = set()

    # -- errors
    def _line_of(self, n):
        mark = getattr(n, 'start_mark', None) or getattr(self.node, 'start_mark', None)
        return mark.line + 1 if mark is not None else 1

    def key_path(self, key):
        if not key:
            return self.path if self.path else '(top level)'
        return key if not self.path else self.path + '.' + key

    def raise_at(self, line, key_path, problem):
        raise ConfigError('%s: %s: %s (line %d)' % (self.file, key_path, problem, line))

    def fail(self, key, problem):
        at = self.node
        if key:
            k = self._key_node(key)
            if k is not None:
                at = k
        self.raise_at(self._line_of(at), self.key_path(key), problem)

    # -- access
    def _items(self):
        if not isinstance(self.node, yaml.MappingNode):
            return []
        return self.node.value

    def _key_node(self, key):
        for k, v in self._items():
            if isinstance(k, yaml.ScalarNode) and k.value == key:
                return k
        return None

    def _raw(self, key):
        for k, v in self._items():
            if isinstance(k, yaml.ScalarNode) and k.value == key:
                return v
        return None

    def is_map(self):
        return isinstance(self.node, yaml.MappingNode)

    def has(self, key):
        v = self._raw(key)
        return self.is_map() and v is not None and not _is_null(v)

    def value(self, key, required=False):
        self.used.add(key)
        v = self._raw(key)
        if not self.is_map() or v is None or _is_null(v):
            if required:
                self.fail('', "missing required key '%s'" % key)
            return None
        return v

    def _scalar_text(self, key, n, type_name):
        if not isinstance(n, yaml.ScalarNode):
            self.fail(key, 'expected ' + type_name)
        return n.value

    def _number(self, key, n, type_name='a number'):
        text = self._scalar_text(key, n, type_name)
        v = _parse_double(text)
        if v is None:
            self.fail(key, "expected %s, got '%s'" % (type_name, text))
        return v

    def _check_range(self, key, v, r):
        if not math.isfinite(v) or not r.contains(v):
            self.fail(key, 'value %s out of range: must be %s' % (_fmt(v), r.describe()))

    def get(self, key, default, r=Range()):
        n = self.value(key)
        if n is None:
            return default
        v = self._number(key, n)
        self._check_range(key, v, r)
        return v

    def get_opt(self, key, r=Range()):
        """params.cc get_opt: None when absent (a null value counts as read)."""
        return self.get(key, None, r)

    def get_str(self, key, default):
        n = self.value(key)
        if n is None:
            return default
        return self._scalar_text(key, n, 'a string')

    def get_enum(self, key, default, choices):
        s = self.get_str(key, default)
        if s in choices:
            return s
        self.fail(key, "unknown value '%s': must be one of %s" % (s, ', '.join(choices)))

    def get_vector(self, key, default, count, r=Range()):
        v = self.value(key)
        if v is None:
            return list(default)
        if not isinstance(v, yaml.SequenceNode) or len(v.value) != count:
            self.fail(key, 'expected a list of %d numbers' % count)
        out = []
        for item in v.value:
            x = self._number(key, item)
            self._check_range(key, x, r)
            out.append(x)
        return out

    def get_deg(self, key, default_rad, range_deg):
        n = self.value(key)
        if n is None:
            return default_rad
        deg = self._number(key, n, 'a number (degrees)')
        self._check_range(key, deg, range_deg)
        return deg * K_PI / 180.0

    def require(self, key, r=Range()):
        self.value(key, True)
        return self.get(key, 0.0, r)

    def child(self, key, required=False):
        n = self.value(key, required)
        if n is None:
            return Node(None, self.file, self.key_path(key))
        if not isinstance(n, yaml.MappingNode):
            self.fail(key, 'expected a mapping of keys to values')
        return Node(n, self.file, self.key_path(key))

    def list(self, key, required=False):
        n = self.value(key, required)
        if n is None:
            return []
        if not isinstance(n, yaml.SequenceNode):
            self.fail(key, 'expected a list')
        out = []
        for i, item in enumerate(n.value):
            p = '%s[%d]' % (self.key_path(key), i)
            if not isinstance(item, yaml.MappingNode):
                self.raise_at(self._line_of(item), p, 'expected a mapping of keys to values')
            out.append(Node(item, self.file, p))
        return out

    def finish(self):
        if not self.is_map():
            return
        for k, v in self._items():
            name = k.value if isinstance(k, yaml.ScalarNode) else str(k)
            if name not in self.used:
                self.raise_at(self._line_of(k), self.key_path(name), 'unknown key')


def parse_yaml(text, name):
    try:
        root = yaml.compose(text, Loader=yaml.BaseLoader)
    except yaml.YAMLError as e:
        mark = getattr(e, 'problem_mark', None)
        raise ConfigError('%s: YAML syntax error: %s (line %d)'
                          % (name, getattr(e, 'problem', e), mark.line + 1 if mark else 1))
    if not isinstance(root, yaml.MappingNode):
        raise ConfigError('%s: the file must be a YAML mapping of keys to values (line 1)' % name)
    return Node(root, name, '')


def read_text_file(path):
    try:
        with open(path, encoding='utf-8') as f:
            return f.read()
    except OSError as e:
        raise ConfigError('%s: cannot read: %s' % (path, e.strerror or e))


def resolve_relative(relative_to_file, path):
    """config.cc resolve_relative: a relative path is taken from the directory of the file."""
    if not path or path[0] == '/':
        return path
    slash = relative_to_file.rfind('/')
    if slash < 0:
        return path
    return relative_to_file[:slash + 1] + path


# ---------------------------------------------------------------------------------------------
# The robot model: the few numbers the controller needs (src/common/bluebot.cc, with its
# defaults). Its other keys are not checked here.


class FinParams:
    def __init__(self, max_force_n, full_scale_hz, max_hz, min_hz):
        self.max_force_n = max_force_n
        self.full_scale_hz = full_scale_hz
        self.max_hz = max_hz
        self.min_hz = min_hz


class BluebotModel:
    def __init__(self):
        self.hull_center_m = [0.050, 0.0, 0.040]
        self.net_buoyancy_n = 0.001
        self.fins = [FinParams(0.020, 3.0, 3.0, 1.4), FinParams(0.006, 10.0, 10.0, 2.5),
                     FinParams(0.006, 10.0, 10.0, 2.5), FinParams(0.020, 6.0, 6.0, 0.0)]


def load_bluebot(root):
    m = BluebotModel()
    body = root.child('body')
    m.hull_center_m = body.get_vector('hull_center_m', m.hull_center_m, 3)
    m.net_buoyancy_n = body.get('net_buoyancy_n', m.net_buoyancy_n, Range.closed(-1.0, 1.0))
    fins = root.child('fins')
    for i, name in enumerate(FIN_NAMES):
        n = fins.child(name)
        f = m.fins[i]
        f.max_force_n = n.get('max_force_n', f.max_force_n, Range.positive())
        f.full_scale_hz = n.get('full_scale_hz', f.full_scale_hz, Range.positive())
        f.max_hz = n.get('max_hz', f.max_hz, Range.positive())
        f.min_hz = n.get('min_hz', f.min_hz, Range.non_negative())
        if f.min_hz > f.max_hz:
            n.fail('min_hz', 'must not exceed max_hz')
        n.finish()
    return m


# ---------------------------------------------------------------------------------------------
# Parameters (params.cc). Attribute names and defaults are those of controller.h.

LEADER, FOLLOWER = 'leader', 'follower'


class ScriptEntry:
    def __init__(self):
        self.at_s = 0.0
        self.caudal_hz = self.pectoral_left_hz = self.pectoral_right_hz = None
        self.dorsal_hz = self.depth_m = None


class LeaderParams:
    def __init__(self):
        self.motion = 'straight'
        self.caudal_hz = 1.2
        self.pectoral_left_hz = 0.0
        self.pectoral_right_hz = 0.0
        self.depth_m = None
        self.depth_band_m = 0.02
        self.dorsal_hz = 0.6
        self.script = []

    def copy(self):
        c = LeaderParams()
        c.__dict__.update(self.__dict__)
        c.script = list(self.script)
        return c


class FollowerParams:
    def __init__(self):
        self.law = 'zones'
        self.alpha_rad = deg2rad(90.0)
        self.lateral_m = 0.2
        self.slot_distance = 'horizontal'
        self.dead_m = 0.1
        self.approach_m = 1.0
        self.follow_law = 'linear'
        self.follow_max_hz = 3.0
        self.follow_min_hz = 1.2
        self.follow_constant_hz = 1.2
        self.dead = 'stop'
        self.back_up_hz = 1.0
        self.approach_target = 'leader'
        self.in_line_m = 0.2
        self.approach_caudal_hz = 3.0
        self.tanh_scale_m = 0.6
        self.tanh_caudal_max_hz = 3.0
        self.tanh_distance = 'slot'
        self.straight_rad = deg2rad(2.0)
        self.caudal_below_rad = deg2rad(20.0)
        self.spot_turn_rad = deg2rad(155.0)
        self.pectoral_min_hz = 5.0
        self.pectoral_max_hz = 10.0
        self.pectoral_full_rad = deg2rad(180.0)
        self.spot_turn = 'keep_direction'
        self.spot_turn_hz = 10.0
        self.damping_s = DAMPING_S  # 0 under zones' constant follow speed (_load_follower)
        self.max_heading_rate_rad_s = deg2rad(90.0)
        self.avoid_radius_m = 0.15
        self.avoid_slot_frac = 0.7
        self.avoid_escape_frac = 0.8
        self.avoid_vertical_m = 0.10
        self.avoid_front_m = 0.25
        self.avoid_front_rad = deg2rad(45.0)
        self.avoid_caudal_hz = 1.2
        self.leader_center_m = (0.05, 0.0)
        self.pitch_lo_rad = -deg2rad(1.0)
        self.pitch_hi_rad = deg2rad(1.0)
        self.dorsal_hz = 0.6
        self.in_range = 'off'
        self.hold_s = 2.0
        self.search = 'turn'
        self.search_pectoral_hz = 5.0
        self.search_caudal_hz = 0.0
        self.search_dorsal_hz = 0.0
        self.search_dorsal = 'fixed'
        self.search_side = 'last_seen'
        self.stale_s = 1.0
        self.heading_invalid = 'best_fit'
        self.heading_hold_s = 5.0
        self.heading_resolve = 'last_measured'
        self.distance_invalid = 'approximate'
        self.bearing_caudal_hz = 1.2


class ControllerParams:
    def __init__(self, role):
        self.role = role
        self.leader = LeaderParams()
        self.follower = FollowerParams()


def _hz_range(robot, fin):
    return Range.closed(0.0, robot.fins[fin].max_hz)


def _pect_max(robot):
    return cpp_min(robot.fins[PECTORAL_LEFT].max_hz, robot.fins[PECTORAL_RIGHT].max_hz)


def _check_role(b, role):
    t = b.get_enum('type', role, ('leader', 'follower'))
    if (t == 'leader') != (role == LEADER):
        b.fail('type', "the robot is listed under '%s' but its controller says type: %s"
               % ('leaders' if role == LEADER else 'followers', t))


def _load_leader(b, robot):
    p = LeaderParams()
    motion = b.get_enum('motion', 'straight', ('straight', 'circle'))
    if motion == 'circle':
        p.motion = 'circle'
        turn = b.get_enum('turn', 'right', ('right', 'left'))
        p.caudal_hz = 0.3
        if turn == 'right':
            p.pectoral_left_hz = 1.0
        else:
            p.pectoral_right_hz = 1.0
    elif b.has('turn'):
        b.fail('turn', 'only a circling leader turns: set motion: circle')
    p.caudal_hz = b.get('caudal_hz', p.caudal_hz, _hz_range(robot, CAUDAL))
    p.pectoral_left_hz = b.get('pectoral_left_hz', p.pectoral_left_hz,
                               _hz_range(robot, PECTORAL_LEFT))
    p.pectoral_right_hz = b.get('pectoral_right_hz', p.pectoral_right_hz,
                                _hz_range(robot, PECTORAL_RIGHT))
    p.depth_m = b.get_opt('depth_m', Range.non_negative())
    p.depth_band_m = b.get('depth_band_m', p.depth_band_m, Range.non_negative())
    p.dorsal_hz = b.get('dorsal_hz', p.dorsal_hz, _hz_range(robot, DORSAL))
    for e in b.list('script'):
        s = ScriptEntry()
        s.at_s = e.require('at_s', Range.non_negative())
        s.caudal_hz = e.get_opt('caudal_hz', _hz_range(robot, CAUDAL))
        s.pectoral_left_hz = e.get_opt('pectoral_left_hz', _hz_range(robot, PECTORAL_LEFT))
        s.pectoral_right_hz = e.get_opt('pectoral_right_hz', _hz_range(robot, PECTORAL_RIGHT))
        s.dorsal_hz = e.get_opt('dorsal_hz', _hz_range(robot, DORSAL))
        s.depth_m = e.get_opt('depth_m', Range.non_negative())
        e.finish()
        p.script.append(s)
    p.script.sort(key=lambda s: s.at_s)  # stable, as std::stable_sort
    return p


def _load_follower(b, robot):
    p = FollowerParams()
    p.law = b.get_enum('law', 'zones', ('zones', 'tanh'))

    n = b.child('slot')
    p.alpha_rad = n.get_deg('alpha_deg', p.alpha_rad, Range.closed(-180.0, 180.0))
    p.lateral_m = n.get('lateral_m', p.lateral_m, Range.non_negative())
    n.finish()

    p.slot_distance = b.get_enum('slot_distance', 'horizontal', ('horizontal', '3d'))

    n = b.child('zones')
    p.dead_m = n.get('dead_m', p.dead_m, Range.positive())
    p.approach_m = n.get('approach_m', p.approach_m, Range.positive())
    if p.approach_m <= p.dead_m:
        n.fail('approach_m' if n.has('approach_m') else 'dead_m',
               'approach_m (%f) must exceed dead_m (%f)' % (p.approach_m, p.dead_m))
    p.follow_law = n.get_enum('follow_law', 'linear', ('linear', 'constant'))
    p.follow_max_hz = n.get('follow_max_hz', p.follow_max_hz, _hz_range(robot, CAUDAL))
    p.follow_min_hz = n.get('follow_min_hz', p.follow_min_hz, _hz_range(robot, CAUDAL))
    if p.follow_min_hz > p.follow_max_hz:
        n.fail('follow_min_hz' if n.has('follow_min_hz') else 'follow_max_hz',
               'follow_min_hz must not exceed follow_max_hz')
    p.follow_constant_hz = n.get('follow_constant_hz', p.follow_constant_hz,
                                 _hz_range(robot, CAUDAL))
    p.dead = n.get_enum('dead', 'stop', ('stop', 'back_up'))
    p.back_up_hz = n.get('back_up_hz', p.back_up_hz, Range.closed(0.0, _pect_max(robot)))
    n.finish()

    n = b.child('approach')
    p.approach_target = n.get_enum('target', 'leader', ('leader', 'in_line', 'slot'))
    p.in_line_m = p.lateral_m
    p.in_line_m = n.get('in_line_m', p.in_line_m, Range.non_negative())
    p.approach_caudal_hz = n.get('caudal_hz', p.approach_caudal_hz, _hz_range(robot, CAUDAL))
    n.finish()

    n = b.child('tanh')
    p.tanh_scale_m = n.get('scale_m', p.tanh_scale_m, Range.positive())
    p.tanh_caudal_max_hz = n.get('caudal_max_hz', p.tanh_caudal_max_hz, _hz_range(robot, CAUDAL))
    p.tanh_distance = n.get_enum('distance', 'slot', ('slot', 'leader'))
    n.finish()

    n = b.child('steering')
    deg = Range.closed(0.0, 180.0)
    p.straight_rad = n.get_deg('straight_deg', p.straight_rad, deg)
    p.caudal_below_rad = n.get_deg('caudal_below_deg', p.caudal_below_rad, deg)
    p.spot_turn_rad = n.get_deg('spot_turn_deg', p.spot_turn_rad, deg)
    if p.caudal_below_rad < p.straight_rad:
        n.fail('caudal_below_deg', 'must not be below straight_deg')
    if p.spot_turn_rad < p.caudal_below_rad:
        n.fail('spot_turn_deg', 'must not be below caudal_below_deg')
    pect_max = _pect_max(robot)
    p.pectoral_max_hz = cpp_min(p.pectoral_max_hz, pect_max)
    p.pectoral_max_hz = n.get('pectoral_max_hz', p.pectoral_max_hz, Range.closed(0.0, pect_max))
    p.pectoral_min_hz = cpp_min(p.pectoral_min_hz, p.pectoral_max_hz)
    p.pectoral_min_hz = n.get('pectoral_min_hz', p.pectoral_min_hz, Range.closed(0.0, pect_max))
    if p.pectoral_min_hz > p.pectoral_max_hz:
        n.fail('pectoral_min_hz', 'must not exceed pectoral_max_hz')
    p.pectoral_full_rad = n.get_deg('pectoral_full_deg', p.pectoral_full_rad,
                                    Range(0.0, 180.0, True, False))
    # the default: 0 under the zones' constant follow speed
    p.damping_s = 0.0 if p.law == 'zones' and p.follow_law == 'constant' else DAMPING_S
    p.damping_s = n.get('damping_s', p.damping_s, Range.closed(0.0, 10.0))
    p.spot_turn = n.get_enum('spot_turn', 'keep_direction', ('keep_direction', 'right_keep_other'))
    p.spot_turn_hz = p.pectoral_max_hz
    p.spot_turn_hz = n.get('spot_turn_hz', p.spot_turn_hz, Range.closed(0.0, pect_max))
    n.finish()

    n = b.child('avoid')
    p.avoid_radius_m = n.get('radius_m', p.avoid_radius_m, Range.non_negative())
    p.avoid_slot_frac = n.get('slot_frac', p.avoid_slot_frac, Range.closed(0.0, 1.0))
    p.avoid_escape_frac = n.get('escape_frac', p.avoid_escape_frac, Range.closed(0.0, 1.0))
    p.avoid_caudal_hz = n.get('caudal_hz', p.avoid_caudal_hz, _hz_range(robot, CAUDAL))
    p.avoid_vertical_m = n.get('vertical_m', p.avoid_vertical_m, Range.non_negative())
    p.avoid_front_m = n.get('front_m', p.avoid_front_m, Range.non_negative())
    p.avoid_front_rad = n.get_deg('front_deg', p.avoid_front_rad, Range.closed(0.0, 180.0))
    n.finish()
    p.leader_center_m = (robot.hull_center_m[0], robot.hull_center_m[1])

    n = b.child('depth')
    rng = n.get_vector('pitch_range_deg', [rad2deg(p.pitch_lo_rad), rad2deg(p.pitch_hi_rad)], 2,
                       Range.closed(-90.0, 90.0))
    if rng[0] > rng[1]:
        n.fail('pitch_range_deg', 'inverted range [%f, %f]: write the lower bound first, '
               'e.g. [-45, -40]' % (rng[0], rng[1]))
    p.pitch_lo_rad = deg2rad(rng[0])
    p.pitch_hi_rad = deg2rad(rng[1])
    p.dorsal_hz = n.get('dorsal_hz', p.dorsal_hz, _hz_range(robot, DORSAL))
    p.in_range = n.get_enum('in_range', 'off', ('off', 'hold'))
    n.finish()

    n = b.child('lost')
    p.hold_s = n.get('hold_s', p.hold_s, Range.non_negative())
    p.search = n.get_enum('search', 'turn', ('turn', 'stop'))
    p.search_pectoral_hz = n.get('search_pectoral_hz', p.search_pectoral_hz,
                                 Range.closed(0.0, _pect_max(robot)))
    p.search_caudal_hz = n.get('search_caudal_hz', p.search_caudal_hz, _hz_range(robot, CAUDAL))
    dorsal = robot.fins[DORSAL]
    p.search_dorsal_hz = cpp_clamp(robot.net_buoyancy_n / dorsal.max_force_n * dorsal.full_scale_hz,
                                   0.0, dorsal.max_hz)
    p.search_dorsal_hz = n.get('search_dorsal_hz', p.search_dorsal_hz, _hz_range(robot, DORSAL))
    p.search_dorsal = n.get_enum('search_dorsal', 'fixed', ('fixed', 'hold'))
    p.search_side = n.get_enum('search_side', 'last_seen', ('last_seen', 'right', 'left'))
    p.stale_s = n.get('stale_s', p.stale_s, Range.positive())
    p.heading_invalid = n.get_enum('heading_invalid', 'best_fit',
                                   ('best_fit', 'assume_away', 'standoff', 'leader', 'lost', 'last'))
    p.distance_invalid = n.get_enum('distance_invalid', 'approximate',
                                    ('bearing', 'lost', 'approximate'))
    p.heading_hold_s = n.get('heading_hold_s', p.heading_hold_s, Range.non_negative())
    p.heading_resolve = n.get_enum('heading_resolve', 'last_measured', ('last_measured', 'none'))
    p.bearing_caudal_hz = n.get('bearing_caudal_hz', p.bearing_caudal_hz, _hz_range(robot, CAUDAL))
    n.finish()
    return p


def load_controller_params(block, robot, role):
    """params.cc load_controller_params: the robot's `controller:` block (a Node)."""
    p = ControllerParams(role)
    _check_role(block, role)
    if role == LEADER:
        p.leader = _load_leader(block, robot)
    else:
        p.follower = _load_follower(block, robot)
    block.finish()
    return p


# ---------------------------------------------------------------------------------------------
# Estimates (convert.cc from_message for leader_estimate_t).


class LeaderObservation:
    __slots__ = ('bearing_rad', 'pitch_rad', 'distance_m', 'heading_rad', 'position_m',
                 'distance_valid', 'heading_valid', 'num_blobs')

    def copy(self):
        c = LeaderObservation()
        for k in self.__slots__:
            setattr(c, k, getattr(self, k))
        return c


class LeaderEstimate:
    __slots__ = ('utime', 'tick', 'robot_id', 'seen', 'num_blobs', 'leaders')


def from_message(m):
    """A decoded leader_estimate_t -> LeaderEstimate, or None when num_leaders does not match."""
    if m.num_leaders < 0 or m.num_leaders != len(m.leaders):
        return None
    e = LeaderEstimate()
    e.utime = int(m.utime)
    e.tick = int(m.tick)
    e.robot_id = int(m.robot_id)
    e.seen = bool(m.seen)
    e.num_blobs = int(m.num_blobs)
    e.leaders = []
    for lo in m.leaders:
        o = LeaderObservation()
        o.bearing_rad = float(lo.bearing_rad)
        o.pitch_rad = float(lo.pitch_rad)
        o.distance_m = float(lo.distance_m)
        o.heading_rad = float(lo.heading_rad)
        o.position_m = (float(lo.position_m[0]), float(lo.position_m[1]), float(lo.position_m[2]))
        o.distance_valid = bool(lo.distance_valid)
        o.heading_valid = bool(lo.heading_valid)
        o.num_blobs = int(lo.num_blobs)
        e.leaders.append(o)
    return e


def _all_finite(v):
    return all(math.isfinite(x) for x in v)


def usable(o):
    """The observation's numbers this controller may act on."""
    if not finite(o.bearing_rad) or not finite(o.pitch_rad):
        return False
    if o.distance_valid and (not finite(o.distance_m) or not _all_finite(o.position_m)):
        return False
    if o.heading_valid and not finite(o.heading_rad):
        return False
    return True


# ---------------------------------------------------------------------------------------------
# The controller (controller.cc).

K_AVOID_PUSH = 2.0
DAMPING_S = 1.0  # steering.damping_s but under zones' constant follow speed (kDampingS)

MODE_IDLE, MODE_LEADER, MODE_APPROACH, MODE_FOLLOW, MODE_DEAD = (
    'idle', 'leader', 'approach', 'follow', 'dead')
MODE_TANH, MODE_BEARING_ONLY, MODE_HOLD, MODE_SEARCH, MODE_AVOID = (
    'tanh', 'bearing_only', 'hold', 'search', 'avoid')
STEER_NONE, STEER_STRAIGHT, STEER_TURN, STEER_SPOT_TURN = 'none', 'straight', 'turn', 'spot_turn'


class Controller:
    """One robot's controller. step(inputs) -> (caudal, pectoral_left, pectoral_right, dorsal) Hz.
    After a step: .mode and .steer (mode_name / steer_name of the C++), .target_m,
    .zone_distance_m, .followed_index, .stats (cycles, lost_cycles, clamps), and .branches:
    counts of the rules that fired (a diagnostic of this port's; the C++ has none)."""

    def __init__(self, params, robot):
        self.p = params
        self.max_hz = [robot.fins[i].max_hz for i in range(NUM_FINS)]
        self.cmd = [0.0] * NUM_FINS
        self.prev_cmd = [0.0] * NUM_FINS
        self.mode = MODE_IDLE
        self.steer = STEER_NONE
        self.stats = {'cycles': 0, 'lost_cycles': 0, 'clamps': 0}
        # Diagnostics only (not in the C++): how often each rule below mode and steer fired.
        self.branches = {}
        self.time_origin_utime = 0
        # Leader state.
        self.live = params.leader.copy()
        self.live.script = []
        self.next_script = 0
        self.have_depth = False
        self.last_depth_m = 0.0
        self.dorsal_on = False
        # Follower state.
        self.stepped = False
        self.last_seen_utime = 0
        self.last_seen_cmd = [0.0] * NUM_FINS
        self.last_bearing_rad = 0.0
        self.have_heading = False
        self.last_heading_rad = 0.0
        self.last_heading_utime = 0
        self.heading_rate_rad_s = 0.0
        self.have_valid_heading = False
        self.valid_heading_rad = 0.0
        self.valid_heading_utime = 0
        self.have_measured_heading = False  # the vision's last valid heading (not a guess)
        self.measured_heading_rad = 0.0
        self.measured_heading_utime = 0
        self.turn_sign = 0
        self.target_m = (0.0, 0.0)
        self.zone_distance_m = 0.0
        self.followed_index = -1

    @property
    def role(self):
        return self.p.role

    def set_time_origin(self, utime):
        self.time_origin_utime = int(utime)

    def command(self):
        return tuple(self.cmd)

    def _count(self, name):
        self.branches[name] = self.branches.get(name, 0) + 1

    # -- one cycle
    def step(self, inputs):
        """inputs: .utime, .estimate (a decoded leader_estimate_t, a LeaderEstimate, or None),
        .has_depth, .depth_m (any object with these attributes)."""
        est = getattr(inputs, 'estimate', None)
        if est is not None and not isinstance(est, LeaderEstimate):
            est = from_message(est)  # None: not an estimate (C++: dropped by the shell)
        return self.step_raw(int(inputs.utime), est, bool(inputs.has_depth), float(inputs.depth_m))

    def step_raw(self, utime, estimate, has_depth, depth_m):
        self.stats['cycles'] += 1
        self.prev_cmd = self.cmd
        self.cmd = [0.0] * NUM_FINS
        self.steer = STEER_NONE
        if self.p.role == LEADER:
            self._step_leader(utime, has_depth, depth_m)
        else:
            self._step_follower(utime, estimate)
        self._clamp_output()
        return tuple(self.cmd)

    def _step_leader(self, utime, has_depth, depth_m):
        self.mode = MODE_LEADER
        live = self.live
        t_s = float(utime - self.time_origin_utime) * 1e-6
        script = self.p.leader.script
        while self.next_script < len(script) and script[self.next_script].at_s <= t_s:
            e = script[self.next_script]
            self.next_script += 1
            self._count('script_entry')
            if e.caudal_hz is not None:
                live.caudal_hz = e.caudal_hz
            if e.pectoral_left_hz is not None:
                live.pectoral_left_hz = e.pectoral_left_hz
            if e.pectoral_right_hz is not None:
                live.pectoral_right_hz = e.pectoral_right_hz
            if e.dorsal_hz is not None:
                live.dorsal_hz = e.dorsal_hz
            if e.depth_m is not None:
                live.depth_m = e.depth_m
        if has_depth and finite(depth_m):
            if not self.have_depth and live.depth_m is None:
                live.depth_m = depth_m  # hold the first reading
            self.have_depth = True
            self.last_depth_m = depth_m
        if self.have_depth and live.depth_m is not None:
            half = 0.5 * live.depth_band_m
            if self.last_depth_m < live.depth_m - half:
                self.dorsal_on = True  # too shallow: dive
            elif self.last_depth_m > live.depth_m + half:
                self.dorsal_on = False  # too deep: rise
        else:
            self.dorsal_on = False  # no depth yet: float (positively buoyant)
        self.cmd[CAUDAL] = live.caudal_hz
        self.cmd[PECTORAL_LEFT] = live.pectoral_left_hz
        self.cmd[PECTORAL_RIGHT] = live.pectoral_right_hz
        self.cmd[DORSAL] = live.dorsal_hz if self.dorsal_on else 0.0

    def _step_follower(self, utime, e):
        f = self.p.follower
        if not self.stepped:
            self.stepped = True
            self.last_seen_utime = utime  # the hold time counts from the first step
        self.followed_index = -1
        fresh = (e is not None and e.seen and
                 float(utime - e.utime) * 1e-6 <= f.stale_s)
        if e is None:
            self._count('no_estimate')
        elif e.seen and not fresh:
            self._count('stale')
        if fresh:
            best = -1
            for i, o in enumerate(e.leaders):
                if not usable(o):
                    continue
                if not o.distance_valid and f.distance_invalid == 'lost':
                    continue
                if not o.heading_valid and o.distance_valid and f.heading_invalid == 'lost':
                    continue
                if best < 0:
                    best = i
                    continue
                b = e.leaders[best]
                if o.distance_valid and (not b.distance_valid or o.distance_m < b.distance_m):
                    best = i
            if best < 0:
                self.have_heading = False
                self._count('none_usable')
            elif len(e.leaders) > 1:
                self._count('chose_%d_of_%d' % (best, len(e.leaders)))
            if best >= 0 and self._follow_observation(e.leaders[best], utime):
                self.followed_index = best
                self.last_seen_utime = utime
                self.last_seen_cmd = list(self.cmd)
                self.last_bearing_rad = math.atan2(self.target_m[1], self.target_m[0])
                return
        self.have_heading = False
        self._lost(utime)

    def _follow_observation(self, seen, utime):
        o = seen.copy()
        f = self.p.follower
        if (not o.distance_valid and f.distance_invalid == 'approximate' and
                finite(o.distance_m) and o.distance_m > 0.0 and _all_finite(o.position_m)):
            o.distance_valid = True  # the vision's range, a few per cent off at most
            self._count('distance_approximate')
        if o.heading_valid:
            self.have_measured_heading = True
            self.measured_heading_rad = o.heading_rad
            self.measured_heading_utime = utime
        elif f.heading_invalid == 'best_fit' and finite(o.heading_rad):
            o.heading_valid = True  # the vision's best guess (NaN when it has none)
            self._count('heading_best_fit')
            # Its mirror puts LED3 as far aside of the line of sight: away or toward us.
            if (f.heading_resolve == 'last_measured' and self.have_measured_heading and
                    float(utime - self.measured_heading_utime) * 1e-6 <= f.heading_hold_s):
                mirror = wrap_angle(2.0 * o.bearing_rad + K_PI - o.heading_rad)
                if (abs(wrap_angle(mirror - self.measured_heading_rad)) <
                        abs(wrap_angle(o.heading_rad - self.measured_heading_rad))):
                    o.heading_rad = mirror
                    self._count('heading_mirrored')
        if not self._follow_law(o, utime):
            return False
        # Never push the leader: no caudal while its hull centre is close ahead of ours.
        px, py, pz = o.position_m
        if f.avoid_front_m > 0.0 and math.isfinite(o.distance_m) and abs(pz) < f.avoid_vertical_m:
            h = hypot(px, py)
            scale = o.distance_m / cpp_max(norm3(px, py, pz), 1e-9)
            cx, cy = self._leader_centre(scale * px, scale * py, o)
            if (h > 0.0 and norm2(cx, cy) < f.avoid_front_m and
                    abs(math.atan2(cy, cx)) < f.avoid_front_rad):
                self.cmd[CAUDAL] = 0.0
                self._count('front_rule')
        return True

    def _follow_law(self, o, utime):
        f = self.p.follower
        self._depth_by_pitch(o.pitch_rad)

        # Relative yaw rate from successive headings.
        self.heading_rate_rad_s = 0.0
        if o.heading_valid:
            if self.have_heading and utime > self.last_heading_utime:
                rate = (wrap_angle(o.heading_rad - self.last_heading_rad) /
                        (float(utime - self.last_heading_utime) * 1e-6))
                if abs(rate) <= f.max_heading_rate_rad_s:
                    self.heading_rate_rad_s = rate
                else:
                    self._count('heading_rate_glitch')
            self.have_heading = True
            self.last_heading_rad = o.heading_rad
            self.last_heading_utime = utime
        else:
            self.have_heading = False

        if not o.distance_valid:
            self.mode = MODE_BEARING_ONLY
            self.target_m = (math.cos(o.bearing_rad), math.sin(o.bearing_rad))
            self.zone_distance_m = 0.0
            self._steer_to(o.bearing_rad, f.bearing_caudal_hz)
            return True

        lx, ly, lz = o.position_m  # leader = position_m.head<2>()
        tx, ty = lx, ly            # target = leader
        d = 0.0
        at_leader_standoff = False
        if o.heading_valid:
            self.have_valid_heading = True
            self.valid_heading_rad = o.heading_rad
            self.valid_heading_utime = utime
        use_last = (not o.heading_valid and f.heading_invalid == 'last' and
                    self.have_valid_heading and
                    float(utime - self.valid_heading_utime) * 1e-6 <= f.heading_hold_s)
        assume_away = (not o.heading_valid and not use_last and
                       f.heading_invalid in ('assume_away', 'last', 'best_fit'))
        if o.heading_valid or use_last or assume_away:
            heading = (o.heading_rad if o.heading_valid
                       else self.valid_heading_rad if use_last
                       else o.bearing_rad)
            if not o.heading_valid:
                self._count('heading_last' if use_last else 'heading_assume_away')
            hx, hy = math.cos(heading), math.sin(heading)
            a = heading + f.alpha_rad
            sx = lx + f.lateral_m * math.cos(a)
            sy = ly + f.lateral_m * math.sin(a)
            tx, ty = sx, sy
            d = hypot(norm2(sx, sy), lz) if f.slot_distance == '3d' else norm2(sx, sy)
            if f.law == 'tanh' and f.tanh_distance == 'leader':
                d = norm2(lx, ly)
            if f.law == 'zones' and d > f.approach_m:
                if f.approach_target == 'in_line':
                    tx, ty = lx - f.in_line_m * hx, ly - f.in_line_m * hy
                    self._count('approach_in_line')
                if f.approach_target == 'leader':
                    tx, ty = lx, ly
        elif f.heading_invalid == 'standoff':
            at_leader_standoff = True
            self._count('heading_standoff')
            d = cpp_max(0.0, norm2(lx, ly) - f.lateral_m)
        else:  # leader ('lost' was filtered out before)
            self._count('heading_leader')
            d = norm2(lx, ly)
        self.target_m = (tx, ty)
        self.zone_distance_m = d
        bearing = (o.bearing_rad if at_leader_standoff or tx * tx + ty * ty == 0.0
                   else math.atan2(ty, tx))

        if f.avoid_radius_m > 0.0 and not at_leader_standoff and abs(lz) < f.avoid_vertical_m:
            cx, cy = self._leader_centre(lx, ly, o)
            around = self._avoid_bearing(cx, cy, tx - f.leader_center_m[0],
                                         ty - f.leader_center_m[1])
            if around is not None:
                self.mode = MODE_AVOID
                # zones: the approach speed in whichever zone but the dead zone (stopped)
                caudal = (f.tanh_caudal_max_hz * math.tanh(d / f.tanh_scale_m) if f.law == 'tanh'
                          else 0.0 if d < f.dead_m else f.approach_caudal_hz)
                self._steer_to(around, cpp_min(caudal, f.avoid_caudal_hz))
                if (norm2(cx, cy) < self._avoid_radius() and
                        abs(math.atan2(cy, cx)) > f.avoid_front_rad):
                    self.cmd[CAUDAL] = caudal
                    self._count('avoid_swim_on')
                return True

        if f.law == 'tanh':
            self.mode = MODE_TANH
            self._steer_to(bearing, f.tanh_caudal_max_hz * math.tanh(d / f.tanh_scale_m))
            return True
        if d > f.approach_m:
            self.mode = MODE_APPROACH
            self._steer_to(bearing, f.approach_caudal_hz)
        elif d < f.dead_m:
            self.mode = MODE_DEAD
            if f.dead == 'back_up':
                self.cmd[PECTORAL_LEFT] = f.back_up_hz
                self.cmd[PECTORAL_RIGHT] = f.back_up_hz
        else:
            self.mode = MODE_FOLLOW
            caudal = f.follow_constant_hz
            if f.follow_law == 'linear':
                u = (d - f.dead_m) / (f.approach_m - f.dead_m)  # 0 inner edge, 1 outer
                caudal = f.follow_min_hz + (f.follow_max_hz - f.follow_min_hz) * u
            self._steer_to(bearing, caudal)
        return True

    def _leader_centre(self, led1x, led1y, o):
        """The leader's hull centre from ours, given its LED1 (horizontal, our frame)."""
        c = self.p.follower.leader_center_m
        x = led1x - c[0]
        y = led1y - c[1]
        if o.heading_valid:  # else taken at its LED1
            ch, sh = math.cos(o.heading_rad), math.sin(o.heading_rad)
            x += ch * c[0] - sh * c[1]
            y += sh * c[0] + ch * c[1]
        return x, y

    def _avoid_radius(self):
        f = self.p.follower
        return cpp_max(f.avoid_radius_m, f.avoid_slot_frac * f.lateral_m)

    def _avoid_bearing(self, cx, cy, tx, ty):
        """The bearing round the leader's hull centre (cx, cy), or None when the way is clear."""
        f = self.p.follower
        r = self._avoid_radius()
        dc = norm2(cx, cy)
        dt = norm2(tx, ty)
        if dc == 0.0 or dt == 0.0:
            return None
        ux, uy = tx / dt, ty / dt
        along = cx * ux + cy * uy
        across = ux * cy - uy * cx  # > 0: centre right of path
        inside = dc < r
        if along <= 0.0:
            if not (f.avoid_slot_frac * f.lateral_m > f.avoid_radius_m and
                    dc < f.avoid_escape_frac * r):
                return None
            s = K_AVOID_PUSH * (1.0 - dc / r)
            ax = ux - s * cx / dc
            ay = uy - s * cy / dc
            if ax * ax + ay * ay == 0.0:
                return None
            self._count('avoid_escape')
            return math.atan2(ay, ax)
        if not inside and (along >= dt or abs(across) >= r):
            return None
        side = -1.0 if across > 0.0 else 1.0
        self._count('avoid_inside' if inside else 'avoid_tangent')
        to_centre = math.atan2(cy, cx)
        offset = (0.5 * K_PI + (1.0 - dc / r) * 0.25 * K_PI if inside else math.asin(r / dc))
        return wrap_angle(to_centre + side * offset)

    def _steer_to(self, bearing_rad, caudal_hz):
        f = self.p.follower
        raw = wrap_angle(bearing_rad)
        b = (raw if abs(raw) > f.spot_turn_rad
             else cpp_clamp(raw + f.damping_s * self.heading_rate_rad_s, -f.spot_turn_rad,
                            f.spot_turn_rad))
        ab = abs(b)
        if ab < f.straight_rad:
            self.steer = STEER_STRAIGHT
            self.turn_sign = 0
            self.cmd[CAUDAL] = caudal_hz
            return
        pectoral = 0.0
        if ab > f.spot_turn_rad:
            self.steer = STEER_SPOT_TURN
            if f.spot_turn == 'right_keep_other':
                self.turn_sign = 1
                self.cmd[PECTORAL_LEFT] = f.spot_turn_hz
                self.cmd[PECTORAL_RIGHT] = self.prev_cmd[PECTORAL_RIGHT]
                self._count('spot_turn_right_keep_other')
                return
            if self.turn_sign == 0:
                self.turn_sign = 1 if b > 0.0 else -1  # keep turning the way it began
            pectoral = f.spot_turn_hz
        else:
            self.steer = STEER_TURN
            self.turn_sign = 1 if b > 0.0 else -1
            pectoral = (f.pectoral_min_hz + (f.pectoral_max_hz - f.pectoral_min_hz) *
                        cpp_min(ab / f.pectoral_full_rad, 1.0))
            if ab < f.caudal_below_rad:
                self.cmd[CAUDAL] = caudal_hz
        # The pectoral on the far side: the left one turns the robot right.
        self.cmd[PECTORAL_LEFT if self.turn_sign > 0 else PECTORAL_RIGHT] = pectoral

    def _depth_by_pitch(self, pitch_rad):
        f = self.p.follower
        if pitch_rad > f.pitch_hi_rad:
            self.dorsal_on = True  # leader lower than wanted: dive
        elif pitch_rad < f.pitch_lo_rad:
            self.dorsal_on = False  # leader higher than wanted: rise on buoyancy
        elif f.in_range == 'off':
            self.dorsal_on = False
        self.cmd[DORSAL] = f.dorsal_hz if self.dorsal_on else 0.0
        if self.dorsal_on:
            self._count('dorsal_on')

    def _lost(self, utime):
        f = self.p.follower
        self.stats['lost_cycles'] += 1
        since_s = float(utime - self.last_seen_utime) * 1e-6
        if since_s < f.hold_s:
            self.mode = MODE_HOLD
            self.cmd = list(self.last_seen_cmd)
            return
        self.mode = MODE_SEARCH
        self.turn_sign = 0
        if f.search_dorsal == 'hold':
            self._count('search_dorsal_hold')
            self.cmd[DORSAL] = self.prev_cmd[DORSAL]
        else:
            self.dorsal_on = False
            self.cmd[DORSAL] = f.search_dorsal_hz
        if f.search == 'turn':
            self.steer = STEER_SPOT_TURN
            right = (f.search_side == 'right' or
                     (f.search_side == 'last_seen' and self.last_bearing_rad >= 0.0))
            self.cmd[PECTORAL_LEFT if right else PECTORAL_RIGHT] = f.search_pectoral_hz
            self._count('search_right' if right else 'search_left')
            self.cmd[CAUDAL] = f.search_caudal_hz

    def _clamp_output(self):
        for i in range(NUM_FINS):
            v = self.cmd[i]
            if not finite(v):
                self.cmd[i] = 0.0
                self.stats['clamps'] += 1
                self._count('clamp_non_finite')
            elif v < 0.0:
                self.cmd[i] = 0.0
                self.stats['clamps'] += 1
                self._count('clamp_negative')
            elif v > self.max_hz[i]:
                self.cmd[i] = self.max_hz[i]
                self.stats['clamps'] += 1
                self._count('clamp_max')


# ---------------------------------------------------------------------------------------------
# Loading a robot's controller from a scenario (scenario.cc: `leaders:` then `followers:`, the
# robot id the index in that order; the robot model from `robot_model:`, default ../bluebot.yaml
# relative to the scenario file).


def _robot_blocks(root):
    robots = []
    for role, key in ((LEADER, 'leaders'), (FOLLOWER, 'followers')):
        for r in root.list(key):
            robots.append((role, r))
    return robots


def load_controller_text(scenario_text, scenario_name, robot_id, robot_model_text=None,
                         robot_model_name=None):
    """As load_controller, from the texts (e.g. those a log's SHOAL_RUN_INFO recorded, with the
    profile and --set overrides applied)."""
    root = parse_yaml(scenario_text, scenario_name)
    model_rel = root.get_str('robot_model', '../bluebot.yaml')
    if robot_model_text is None:
        robot_model_name = resolve_relative(scenario_name, model_rel)
        robot_model_text = read_text_file(robot_model_name)
    robot = load_bluebot(parse_yaml(robot_model_text, robot_model_name or model_rel))
    robots = _robot_blocks(root)
    if robot_id < 0 or robot_id >= len(robots):
        raise ConfigError('%s: no robot with id %d (the scenario has %d robots, ids 0 to %d)'
                          % (scenario_name, robot_id, len(robots), len(robots) - 1))
    role, r = robots[robot_id]
    params = load_controller_params(r.child('controller'), robot, role)
    return Controller(params, robot)


def load_controller(scenario_path, robot_id):
    """Returns an object with .step(inputs) -> (caudal_hz, pectoral_left_hz, pectoral_right_hz,
    dorsal_hz) and .set_time_origin(utime) (leader script times). Leader or follower by the
    robot's list. Raises ConfigError 'follower.py: FILE: KEY.PATH: problem (line N)'."""
    try:
        return load_controller_text(read_text_file(scenario_path), scenario_path, int(robot_id))
    except ConfigError as e:
        msg = str(e)
        if not msg.startswith('follower.py: '):
            msg = 'follower.py: ' + msg
        raise ConfigError(msg) from None


def main():
    from shoal import node
    env = node.RobotEnv.from_env()          # .robot_id, .scenario (path), ...
    if not env.scenario:
        sys.stderr.write('follower.py: no scenario: set SHOAL_SCENARIO or pass --scenario FILE\n')
        sys.exit(2)
    try:
        ctrl = load_controller(env.scenario, env.robot_id)
    except ConfigError as e:
        sys.stderr.write('%s\n' % e)
        sys.exit(2)
    node.run_controller(ctrl.step, env, on_first=ctrl.set_time_origin)


if __name__ == '__main__':
    main()
