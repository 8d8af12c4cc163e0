"""Joining a running bus: the main bus and each follower's camera bus, latest message per channel.

A receiving thread keeps, per channel, only the newest message not yet shown (counting the ones
it replaces as skipped); the main thread hands them to the bridge. So a viewer that falls behind
shows the latest state rather than an ever older one, and the run never waits for it: the viewer
only listens.
"""
import json
import math
import select
import statistics
import sys
import threading
import time

import lcm
from shoal import image_t, protocol, shm_images_t

from .bridge import Bridge
from .shm import Frames

ORDER = (protocol.RUN_INFO, protocol.TRUTH)  # handed over first in each round


def camera_bus_url(url, robot_id, shared):
    """As shoal::camera_bus_url: the main bus's port + CAMERA_PORT_OFFSET + id (udpm), or the
    main bus."""
    return url if shared else protocol.offset_url(url, robot_id, protocol.CAMERA_PORT_OFFSET)


class Receiver(threading.Thread):
    def __init__(self, url, shared):
        super().__init__(daemon=True)
        self.url = url
        self.shared = shared
        self.lock = threading.Lock()
        self.pending = {}        # channel -> (data, wall s received)
        self.skipped = {}        # channel -> messages replaced before they were shown
        self.received = 0
        self.buses = [lcm.LCM(url)]
        self.buses[0].subscribe('.*', self.on_message)
        self.camera_ids = set()
        self.frames = Frames(shm_images_t, image_t)   # frames in shared memory, as image_t
        self.stop = threading.Event()

    def on_message(self, channel, data):
        with self.lock:
            self.received += 1
            if channel in self.pending:
                self.skipped[channel] = self.skipped.get(channel, 0) + 1
            self.pending[channel] = (data, time.monotonic())

    def on_shm(self, channel, data):
        # Copied out now: the sim writes the slot again a few cycles later.
        known = len(self.frames.errors)
        try:
            images = self.frames.images(data)
        except Exception:  # a foreign or broken reference: counted as a skipped frame
            self.frames.stale += 1
            return
        if len(self.frames.errors) > known:
            print('shoal-view: %s' % list(self.frames.errors.values())[-1], file=sys.stderr,
                  flush=True)
        for ch, img in images:
            self.on_message(ch, img)

    def add_camera_bus(self, robot_id):
        if robot_id in self.camera_ids or self.shared:
            return
        self.camera_ids.add(robot_id)
        bus = lcm.LCM(camera_bus_url(self.url, robot_id, False))
        bus.subscribe(protocol.robot_channel(robot_id, '(%s|%s)' % (protocol.CAM_LEFT, protocol.CAM_RIGHT)),
                      self.on_message)
        bus.subscribe(protocol.robot_channel(robot_id, protocol.CAMS_SHM), self.on_shm)
        with self.lock:
            self.buses.append(bus)

    def take(self):
        with self.lock:
            out, self.pending = self.pending, {}
        return out

    def run(self):
        while not self.stop.is_set():
            with self.lock:
                buses = list(self.buses)
            ready, _, _ = select.select([b.fileno() for b in buses], [], [], 0.1)
            for b in buses:
                if b.fileno() in ready:
                    b.handle()


class Live:
    """Feeds a bus into `bridge` until stop() or the run's summary (with exit_at_end)."""

    def __init__(self, url, shared, bridge: Bridge, rate=1.0, on_scene=None):
        self.rx = Receiver(url, shared)
        self.bridge = bridge
        self.rate = rate
        self.on_scene = on_scene
        self.stopping = threading.Event()
        self.scene_sent = False
        self.samples = []        # per truth message: (sim s, wall received, wall logged)
        self.truth_logged = 0

    def run(self, exit_at_end=False, max_s=None):
        self.rx.start()
        t0 = time.monotonic()
        while not self.stopping.is_set():
            batch = self.rx.take()
            if not batch:
                time.sleep(0.01)
            for ch in sorted(batch, key=lambda c: (ORDER.index(c) if c in ORDER else len(ORDER), c)):
                data, wall = batch[ch]
                self.bridge.handle(ch, data)
                if ch == protocol.TRUTH and self.bridge.t_last is not None:
                    self.note_truth(wall)
            if not self.scene_sent and self.bridge.scene.known:
                self.scene_sent = True
                for r in self.bridge.scene.followers():
                    self.rx.add_camera_bus(r.id)
                if self.on_scene:
                    self.on_scene(self.bridge.scene)
            if exit_at_end and self.bridge.summary is not None:
                break
            if max_s is not None and time.monotonic() - t0 > max_s:
                break
        self.rx.stop.set()

    def note_truth(self, wall_received):
        self.truth_logged += 1
        self.samples.append((self.bridge.t_last, wall_received, time.monotonic()))

    def stats(self):
        def q(xs, p):
            if not xs:
                return None
            s = sorted(xs)
            return s[min(len(s) - 1, int(math.ceil(p * len(s))) - 1)]
        # When each pose was published, in real time: sim time / rate plus the clock offset
        # of the best-delivered message (so the lag is measured from the fastest delivery).
        handling = [logged - rx for _, rx, logged in self.samples]
        offset = min((rx - t / self.rate for t, rx, _ in self.samples), default=0.0)
        lags = [logged - (t / self.rate + offset) for t, _, logged in self.samples]
        return {'received': self.rx.received, 'truth_logged': self.truth_logged,
                'skipped': dict(self.rx.skipped), 'skipped_total': sum(self.rx.skipped.values()),
                'bad': self.bridge.bad, 'foreign': self.bridge.foreign,
                'handling_median_s': statistics.median(handling) if handling else None,
                'handling_max_s': max(handling) if handling else None,
                'lag_median_s': statistics.median(lags) if lags else None,
                'lag_p99_s': q(lags, 0.99), 'lag_max_s': max(lags) if lags else None,
                'camera_buses': sorted(self.rx.camera_ids),
                'images': self.bridge.counts.get('image', 0),
                'shm_stale': self.rx.frames.stale, 'shm_errors': self.rx.frames.errors}

    def write_stats(self, path):
        with open(path, 'w') as f:
            json.dump(self.stats(), f, indent=1)
