"""shoal.node: the robot side of shoal's bus protocol, for a controller or a vision of one's own.

A controller is one function from a cycle's inputs to a fin command::

    from shoal import node

    def step(inputs):             # inputs.utime, .tick, .estimate (leader_estimate_t or None),
        return (1.2, 0, 0, 0)     # .has_depth, .depth_m -> caudal, pectoral left, right, dorsal Hz

    node.run_controller(step)     # robot, buses and scenario from the SHOAL_* variables

and a vision one function from a cycle's images (or exact LED rays) to a leader estimate
(`run_vision`). What the node does for you, as shoal-controller and shoal-vision do:

- Announces itself on SHOAL_HELLO (its role, robot id, pid, where it listens) at start, every
  0.5 s, and again when it hears a simulator it has not heard before (a new run id). In
  lockstep the simulator starts only when every expected process has announced itself, and
  names the ones that did not.
- Listens on its robot's own bus: the controller on SHOAL_ROBOT_BUS_URL (its DEPTH and LEADER,
  copies of the final SHOAL_TICK and of the simulator's SHOAL_HELLO), the vision on
  SHOAL_CAMERA_BUS_URL (CAM_LEFT, CAM_RIGHT or LED_RAYS, and a copy of each SHOAL_TICK after
  that tick's images). It publishes on the main bus, SHOAL_LCM_URL: FINS and SHOAL_HELLO; the
  vision sends LEADER to the robot's bus too, where its controller waits for it.
- Controller, lockstep (tick >= 0): one cycle per tick, once the tick's depth (leaders) or its
  depth and estimate (followers) are in; a follower whose estimate has not come within
  `estimate_timeout_s` (1 s) of its depth steps without one (estimate None: the lost-leader
  policy). The reply is stamped with the inputs' utime and tick: the simulator waits for
  exactly that tick's command and steps the physics when all have answered. One that does not
  answer within the simulator's response timeout (5 s), or answers with another tick, is named,
  its fins are turned off and the run goes on without it until it announces itself again.
  On hardware (tick -1): leaders step on every depth, followers on every estimate.
- Leaves after the simulator's final tick. A message that does not decode is counted and
  dropped; an exception in your function ends the process with its traceback (shoal-run names
  the process and stops the run).
"""

import argparse
import os
import select
import sys
import time

import lcm

from .depth_t import depth_t
from .fin_cmd_t import fin_cmd_t
from .hello_t import hello_t
from .image_t import image_t
from .leader_estimate_t import leader_estimate_t
from .led_rays_t import led_rays_t
from .tick_t import tick_t

# The protocol's constants and channel names, as the C++ processes have them (shoal.protocol is
# generated from the same cmake/ShoalProtocol.cmake as shoal/protocol.h).
from .protocol import (CAMERA_PORT_OFFSET, HELLO, HELLO_PERIOD_S, ROBOT_PORT_OFFSET, TICK,
                       offset_url)
from . import protocol as _protocol

VERSION = 'shoal.node 1'
# The simulator's own bus when nothing else is said (ttl=0 keeps it on the host).
DEFAULT_URL = _protocol.SIM_BUS_URL


class NodeError(RuntimeError):
    """A setting the node cannot run without (named), or a bus it cannot open."""


def fins(robot_id):
    return _protocol.robot_channel(robot_id, _protocol.FINS)


def depth(robot_id):
    return _protocol.robot_channel(robot_id, _protocol.DEPTH)


def leader(robot_id):
    return _protocol.robot_channel(robot_id, _protocol.LEADER)


def camera(robot_id, cam):
    return _protocol.camera_channel(robot_id, cam)


def led_rays(robot_id):
    return _protocol.robot_channel(robot_id, _protocol.LED_RAYS)


class RobotEnv:
    """Where a robot-side process runs: what shoal-run puts in its environment.

    SHOAL_ROBOT_ID, SHOAL_LCM_URL (the main bus), SHOAL_ROBOT_BUS_URL (the controller's inputs),
    SHOAL_CAMERA_BUS_URL (the vision's inputs), SHOAL_SCENARIO (the scenario file, with any
    --profile and --set already applied), SHOAL_ROBOT_BUS (per-robot or shared), SHOAL_SEED.
    Flags of the same names override them (--robot, --lcm-url, --robot-bus-url,
    --camera-bus-url, --scenario, --robot-bus), to start a process by hand.
    """

    def __init__(self, robot_id, lcm_url, robot_bus_url, camera_bus_url, scenario=None,
                 robot_bus='per-robot', seed=None):
        self.robot_id = robot_id
        self.lcm_url = lcm_url
        self.robot_bus_url = robot_bus_url
        self.camera_bus_url = camera_bus_url
        self.scenario = scenario
        self.robot_bus = robot_bus
        self.seed = seed

    @classmethod
    def from_env(cls, argv=None, environ=None):
        env = os.environ if environ is None else environ
        p = argparse.ArgumentParser(description='a shoal robot-side process')
        p.add_argument('--robot', type=int, default=None)
        p.add_argument('--lcm-url', default=None)
        p.add_argument('--robot-bus', choices=['per-robot', 'shared'], default=None)
        p.add_argument('--robot-bus-url', default=None)
        p.add_argument('--camera-bus-url', default=None)
        p.add_argument('--scenario', default=None)
        a, _ = p.parse_known_args(sys.argv[1:] if argv is None else argv)
        robot = a.robot
        if robot is None:
            text = env.get('SHOAL_ROBOT_ID', '')
            if not text:
                raise NodeError('no robot id: set SHOAL_ROBOT_ID (shoal-run --controller ID=CMD '
                                'does) or pass --robot ID')
            try:
                robot = int(text)
            except ValueError:
                raise NodeError('SHOAL_ROBOT_ID=%r is not a robot id' % text) from None
        if robot < 0:
            raise NodeError('robot id %d: ids are 0, 1, ...' % robot)
        url = a.lcm_url or env.get('SHOAL_LCM_URL') or env.get('LCM_DEFAULT_URL') or DEFAULT_URL
        mode = a.robot_bus or env.get('SHOAL_ROBOT_BUS') or 'per-robot'
        if mode not in ('per-robot', 'shared'):
            raise NodeError('SHOAL_ROBOT_BUS=%r: per-robot or shared' % mode)
        shared = mode == 'shared'
        robot_url = (a.robot_bus_url or env.get('SHOAL_ROBOT_BUS_URL') or
                     (url if shared else offset_url(url, robot, ROBOT_PORT_OFFSET)))
        camera_url = (a.camera_bus_url or env.get('SHOAL_CAMERA_BUS_URL') or
                      (url if shared else offset_url(url, robot, CAMERA_PORT_OFFSET)))
        seed = env.get('SHOAL_SEED')
        return cls(robot, url, robot_url, camera_url, a.scenario or env.get('SHOAL_SCENARIO'),
                   mode, int(seed) if seed else None)


def scenario_role(path, robot_id):
    """'leader' or 'follower': robot ids count the scenario's leaders first, then followers."""
    import yaml
    try:
        with open(path) as f:
            doc = yaml.safe_load(f) or {}
    except OSError as e:
        raise NodeError('cannot read the scenario %s: %s' % (path, e.strerror)) from None
    leaders = doc.get('leaders') or []
    followers = doc.get('followers') or []
    if robot_id < len(leaders):
        return 'leader'
    if robot_id < len(leaders) + len(followers):
        return 'follower'
    raise NodeError('%s has no robot %d (%d leaders, %d followers)'
                    % (path, robot_id, len(leaders), len(followers)))


class Inputs:
    """One control cycle's inputs. estimate: the leader_estimate_t of this cycle, or None."""
    __slots__ = ('utime', 'tick', 'estimate', 'has_depth', 'depth_m')

    def __init__(self, utime, tick, estimate, has_depth, depth_m):
        self.utime = utime
        self.tick = tick
        self.estimate = estimate
        self.has_depth = has_depth
        self.depth_m = depth_m


class InputPairer:
    """Pairs depths and estimates into cycles: the rule of shoal-controller (lockstep.h)."""

    def __init__(self, follower, timeout_s):
        self.follower = follower
        self.timeout_s = timeout_s
        self.has_depth = False
        self.depth_m = 0.0
        self.depth_pending = False
        self.depth_tick = -1
        self.depth_utime = 0
        self.wait_since = 0.0
        self.est_pending = False
        self.est_tick = -1
        self.heard = False
        self.last_est_wall = 0.0
        self.last_tick = -1
        self.timeouts = 0
        self.dropped = 0

    def _emit(self, utime, tick, with_estimate):
        if tick >= 0:
            self.last_tick = tick
            self.depth_pending = False
            if self.est_pending and self.est_tick <= tick:
                self.est_pending = False
        return (utime, tick, with_estimate, self.has_depth, self.depth_m)

    def on_depth(self, utime, tick, depth_m, wall):
        if not self.heard:
            self.heard = True
            self.last_est_wall = wall
        if 0 <= tick <= self.last_tick:
            self.dropped += 1
            return None
        self.has_depth = True
        self.depth_m = depth_m
        if not self.follower:
            return self._emit(utime, tick, False)
        if tick < 0:
            if wall - self.last_est_wall > self.timeout_s:
                self.timeouts += 1
                return self._emit(utime, tick, False)
            return None
        if self.est_pending and self.est_tick == tick:
            return self._emit(utime, tick, True)
        if not self.depth_pending:
            self.wait_since = wall
        self.depth_pending = True
        self.depth_tick = tick
        self.depth_utime = utime
        return None

    def on_estimate(self, utime, tick, wall):
        self.heard = True
        self.last_est_wall = wall
        if not self.follower:
            return None
        if tick < 0:
            return self._emit(utime, tick, True)
        if tick <= self.last_tick or (self.depth_pending and tick < self.depth_tick):
            self.dropped += 1
            return None
        if self.depth_pending and tick == self.depth_tick:
            return self._emit(self.depth_utime, tick, True)
        self.est_pending = True
        self.est_tick = tick
        return None

    @property
    def waiting(self):
        """A follower's depth waits for the estimate of its tick (InputPairer::waiting)."""
        return self.follower and self.depth_pending

    def on_wall(self, wall):
        if not self.follower or not self.depth_pending or wall - self.wait_since <= self.timeout_s:
            return None
        self.timeouts += 1
        return self._emit(self.depth_utime, self.depth_tick, False)


def _open(url, what):
    try:
        return lcm.LCM(url)
    except (RuntimeError, OSError) as e:
        raise NodeError('cannot open the %s %s: %s (multicast needs a route: sudo ip route add '
                        '224.0.0.0/4 dev lo, or a private namespace)' % (what, url, e)) from None


class _Node:
    """The shared part: buses, announcements, the wait loop, bad-message counts."""

    def __init__(self, env, role, in_url):
        self.env = env
        self.main = _open(env.lcm_url, 'main bus')
        self.inp = self.main if in_url == env.lcm_url else _open(in_url, 'robot bus')
        self.hello = hello_t()
        self.hello.role = role
        self.hello.robot_id = env.robot_id
        self.hello.pid = os.getpid()
        self.hello.version = VERSION
        self.hello.run_id = ''
        self.hello.robot_bus_url = in_url
        self.runs = set()
        self.last_hello = 0.0
        self.bad = 0
        self.final_tick = -1
        self.final_wall = 0.0
        self.subscribe(HELLO, self._on_hello)
        self.subscribe(TICK, self._on_tick)

    def subscribe(self, channel, handler):
        def safe(ch, data):
            handler(data)
        self.inp.subscribe(channel, safe)

    def decode(self, cls, data):
        try:
            return cls.decode(data)
        except Exception:  # a foreign or truncated message: counted, dropped
            self.bad += 1
            return None

    def say_hello(self):
        self.hello.utime = int(time.time() * 1e6)
        self.main.publish(HELLO, self.hello.encode())
        self.last_hello = time.monotonic()

    def _on_hello(self, data):
        h = self.decode(hello_t, data)
        if h is not None and h.role == hello_t.ROLE_SIM and h.run_id not in self.runs:
            self.runs.add(h.run_id)
            self.hello.run_id = h.run_id
            self.say_hello()

    def _on_tick(self, data):
        t = self.decode(tick_t, data)
        if t is None:
            return
        self.on_tick(t)
        if t.final_tick:
            self.final_tick = t.tick
            self.final_wall = time.monotonic()

    def on_tick(self, t):
        pass

    def handle(self, timeout_s):
        """Waits up to timeout_s for the input bus and handles what arrived."""
        fd = self.inp.fileno()
        ready, _, _ = select.select([fd], [], [], timeout_s)
        if ready:
            self.inp.handle()
            # Drain whatever else is already there before looking at the clock again.
            while select.select([fd], [], [], 0)[0]:
                self.inp.handle()
        if time.monotonic() - self.last_hello >= HELLO_PERIOD_S:
            self.say_hello()


def run_controller(step, env=None, follower=None, on_first=None, estimate_timeout_s=1.0):
    """Runs `step(inputs) -> (caudal, pectoral_left, pectoral_right, dorsal)` (Hz) in a robot's
    place until the simulator's final tick. follower: taken from the scenario when None.
    on_first(utime): on hardware (tick -1), called with the first input's utime before the first
    step (a leader script's time origin: there utime is the robot's clock)."""
    env = env or RobotEnv.from_env()
    if follower is None:
        if not env.scenario:
            raise NodeError('no scenario: set SHOAL_SCENARIO or pass --scenario FILE (it says '
                            'whether robot %d leads or follows)' % env.robot_id)
        follower = scenario_role(env.scenario, env.robot_id) == 'follower'
    node = _Node(env, hello_t.ROLE_CONTROLLER, env.robot_bus_url)
    pairer = InputPairer(follower, estimate_timeout_s)
    state = {'estimate': None, 'started': False, 'cycles': 0}
    channel = fins(env.robot_id)
    rid = env.robot_id

    def do_step(cycle):
        utime, tick, with_estimate, has_depth, depth_m = cycle
        if not state['started']:
            state['started'] = True
            if on_first is not None and tick < 0:
                on_first(utime)  # hardware: utime is the robot's clock
        cmd = step(Inputs(utime, tick, state['estimate'] if with_estimate else None,
                          has_depth, depth_m))
        m = fin_cmd_t()
        m.utime = utime
        m.tick = tick
        m.robot_id = rid
        m.caudal_hz, m.pectoral_left_hz, m.pectoral_right_hz, m.dorsal_hz = (float(v) for v in cmd)
        node.main.publish(channel, m.encode())
        state['cycles'] += 1

    def on_depth(data):
        d = node.decode(depth_t, data)
        if d is None or d.robot_id != rid:
            node.bad += d is not None
            return
        c = pairer.on_depth(d.utime, d.tick, d.depth_m, time.monotonic())
        if c:
            do_step(c)

    def on_estimate(data):
        e = node.decode(leader_estimate_t, data)
        if e is None or e.num_leaders != len(e.leaders):
            node.bad += e is not None
            return
        state['estimate'] = e
        c = pairer.on_estimate(e.utime, e.tick, time.monotonic())
        if c:
            do_step(c)

    node.subscribe(depth(rid), on_depth)
    if follower:
        node.subscribe(leader(rid), on_estimate)
    node.say_hello()
    try:
        while True:
            node.handle(0.02)
            now = time.monotonic()
            c = pairer.on_wall(now)
            if c:
                do_step(c)
            # After the final tick: at once when no cycle waits for its estimate.
            if node.final_tick >= 0 and (pairer.last_tick >= node.final_tick or
                                         not pairer.waiting or
                                         now - node.final_wall > estimate_timeout_s + 0.5):
                break
    except KeyboardInterrupt:
        pass
    sys.stderr.write('shoal.node: robot %d (%s) controller: %d cycles, %d estimate timeouts, '
                     '%d late inputs, %d bad messages\n'
                     % (rid, 'follower' if follower else 'leader', state['cycles'],
                        pairer.timeouts, pairer.dropped, node.bad))
    return 0


class Frame:
    """One vision cycle's inputs: the two camera images (image_t, 8-bit grayscale, row-major;
    either may be None when only one came) or, in analytic perception, the exact LED directions
    (led_rays_t: unit vectors in the robot frame).

    The images are the frames as the Bluebot's cameras deliver them: the camera modules are
    mounted upside down, so a frame is the upright view turned by 180 degrees. Raw pixel
    (row, col) is upright pixel (height - 1 - row, width - 1 - col), as the robots' own code turns
    each blob centroid back before its lens model (lcmtypes/shoal_image_t.lcm); the gray level is
    the camera's blue channel."""
    __slots__ = ('utime', 'tick', 'left', 'right', 'rays')

    def __init__(self, utime, tick, left=None, right=None, rays=None):
        self.utime = utime
        self.tick = tick
        self.left = left
        self.right = right
        self.rays = rays


def run_vision(process, env=None):
    """Runs `process(frame) -> leader_estimate_t or None` (None: nothing seen) in a robot's
    vision's place until the simulator's final tick. The estimate is stamped with the frame's
    utime, tick and the robot id, and published on the main bus and the robot's bus."""
    env = env or RobotEnv.from_env()
    node = _Node(env, hello_t.ROLE_VISION, env.camera_bus_url)
    rid = env.robot_id
    out = [node.main] if env.robot_bus_url == env.lcm_url else [_open(env.robot_bus_url, 'robot bus'), node.main]
    channel = leader(rid)
    pending = {}  # tick -> Frame
    stats = {'cycles': 0, 'seen': 0}

    def publish(frame):
        e = process(frame)
        if e is None:
            e = leader_estimate_t()
            e.seen = False
            e.num_blobs = 0
            e.num_leaders = 0
            e.leaders = []
        e.utime = frame.utime
        e.tick = frame.tick
        e.robot_id = rid
        e.num_leaders = len(e.leaders)
        data = e.encode()
        for bus in out:  # the robot's bus first: its controller waits for it
            bus.publish(channel, data)
        stats['cycles'] += 1
        stats['seen'] += bool(e.seen)

    def on_image(cam):
        def handler(data):
            m = node.decode(image_t, data)
            if m is None or m.robot_id != rid:
                node.bad += m is not None
                return
            f = pending.setdefault(m.tick, Frame(m.utime, m.tick))
            if cam == 0:
                f.left = m
            else:
                f.right = m
        return handler

    def on_rays(data):
        m = node.decode(led_rays_t, data)
        if m is None or m.robot_id != rid:
            node.bad += m is not None
            return
        publish(Frame(m.utime, m.tick, rays=m))

    def on_tick(t):
        # The simulator sends a tick after all of its images: close every cycle up to it.
        for k in sorted(k for k in pending if k <= t.tick):
            publish(pending.pop(k))

    node.on_tick = on_tick
    node.subscribe(camera(rid, 0), on_image(0))
    node.subscribe(camera(rid, 1), on_image(1))
    node.subscribe(led_rays(rid), on_rays)
    node.say_hello()
    try:
        while node.final_tick < 0:
            node.handle(0.1)
    except KeyboardInterrupt:
        pass
    for k in sorted(pending):
        publish(pending.pop(k))
    sys.stderr.write('shoal.node: robot %d vision: %d cycles, %d seen, %d bad messages\n'
                     % (rid, stats['cycles'], stats['seen'], node.bad))
    return 0


def main_guard(fn):
    """Runs fn(); a NodeError becomes 'PROGRAM: error: ...' and exit status 2."""
    try:
        return fn()
    except NodeError as e:
        sys.stderr.write('%s: error: %s\n' % (os.path.basename(sys.argv[0]), e))
        return 2
