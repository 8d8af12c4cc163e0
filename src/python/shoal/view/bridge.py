"""LCM messages to Rerun entities, on the simulation time line ("sim", from each message's utime).

Entity tree (the layout in layout.py shows it):
  /tank                      the world frame (z down), walls and water surface (static)
  /tank/robots/R<i>          pose from SHOAL_TRUTH; hull box and LEDs below it (lit: blue)
  /tank/trails/R<i>          the last TRAIL_S seconds of its LED1's track
  /tank/slots/R<i>           a follower's target slot
  /cams/R<i>/left|right      camera images, turned upright for people (a frame comes as the camera
                             delivers it, turned by 180 degrees: image_t.lcm); .../blobs: the
                             vision's blobs (upright pixels) and what it made of each
  /plots/dist_leader/R<i>    3D distance LED1 to the nearest leader's LED1, m
  /plots/dist_slot/R<i>      horizontal distance to its slot, m
  /plots/depth/R<i>          its pressure sensor, m
  /plots/fins/R<i>/<fin>     commanded frequencies, Hz
  /plots/estimate/R<i>/<quantity>/{vision,truth}   bearing and heading (deg) and distance (m)
  /events                    timeouts, rejoins and failures (the run's summary), contacts
"""
import math
import re

import rerun as rr

from shoal import (depth_t, fin_cmd_t, hello_t, image_t, leader_estimate_t, led_rays_t, protocol,
                   run_info_t, run_summary_t, tick_t, truth_t)

from .scene import LED_DARK, LED_LIT, WALL, WATER, Scene, in_robot_frame, slot_position, wrap

try:  # the vision's per-cycle blobs, when this build publishes them
    from shoal import vision_blob_t, vision_blobs_t
except ImportError:  # pragma: no cover - older builds
    vision_blob_t = vision_blobs_t = None

TRAIL_S = 30.0          # trail length, simulated s
TRAIL_EVERY_S = 0.5     # a trail is redrawn at most this often
CONTACT_M = 0.10        # LED1s closer than this: a contact (as docs/VALIDATION.md counts them)
FINS = ('caudal', 'pectoral_left', 'pectoral_right', 'dorsal')
BLOB_COLORS = {  # role -> colour; names in BLOB_ROLES
    'led1': (60, 255, 60), 'led2': (60, 220, 160), 'led3': (160, 255, 60),
    'reflection': (255, 60, 60), 'duplicate': (200, 200, 200), 'rejected': (255, 160, 0),
    'unused': (120, 120, 255), 'lone': (255, 255, 60)}
ROBOT_CHANNEL = protocol.ROBOT_CHANNEL
EVENT_TIME = re.compile(r'\(t = ([0-9.]+) s\)|at t = ([0-9.]+) s')


def constant_names(prefix):
    """vision_blob_t's ROLE_* or REASON_* constants: value -> lower-case name."""
    if vision_blob_t is None:
        return {}
    return {getattr(vision_blob_t, n): n[len(prefix):].lower()
            for n in dir(vision_blob_t) if n.startswith(prefix)}


def upright(frame):
    """A raw camera frame (row-major, as the Bluebot's upside-down camera module delivers it)
    turned by 180 degrees into the upright view, where the vision's blob marks are: the turn
    reverses the order of the pixels."""
    return bytes(frame)[::-1]


class Bridge:
    """Feed it (channel, data) in log order with handle(); it logs to the recording `rec`."""

    def __init__(self, rec, scene=None):
        self.rec = rec
        self.scene = scene or Scene()
        self.scene_logged = False
        self.counts = {}        # channel kind -> messages logged
        self.bad = 0            # messages that did not decode
        self.foreign = 0        # channels this viewer does not know
        self.t_first = None
        self.t_last = None      # simulated s of the last time-stamped message
        self.truth = None       # the last truth_t
        self.trail = {}         # robot -> [(t, x, y, z)]
        self.trail_logged = {}  # robot -> t of the last trail drawn
        self.contacts = set()   # pairs in contact now
        self.leds_on = {}
        self.hellos = set()
        self.summary = None
        self.roles = constant_names('ROLE_')
        self.reasons = constant_names('REASON_')

    # ---- plumbing

    def at(self, utime):
        t = utime * 1e-6
        self.rec.set_time('sim', duration=t)
        if self.t_first is None or t < self.t_first:
            self.t_first = t
        if self.t_last is None or t > self.t_last:
            self.t_last = t
        return t

    def log(self, path, *what, static=False):
        self.rec.log(path, *what, static=static)

    def count(self, kind):
        self.counts[kind] = self.counts.get(kind, 0) + 1

    def decode(self, cls, data):
        try:
            return cls.decode(data)
        except Exception:  # a foreign or broken message: counted, dropped
            self.bad += 1
            return None

    def handle(self, channel, data):
        m = ROBOT_CHANNEL.match(channel)
        if m:
            rid, kind = int(m.group(1)), m.group(2)
            if kind in (protocol.CAM_LEFT, protocol.CAM_RIGHT):
                return self.on_image(rid, self.decode(image_t, data))
            if kind == protocol.DEPTH:
                return self.on_depth(rid, self.decode(depth_t, data))
            if kind == protocol.LEADER:
                return self.on_estimate(rid, self.decode(leader_estimate_t, data))
            if kind == protocol.FINS:
                return self.on_fins(rid, self.decode(fin_cmd_t, data))
            if kind == protocol.BLOBS and vision_blobs_t is not None:
                return self.on_blobs(rid, self.decode(vision_blobs_t, data))
            if kind == protocol.LED_RAYS:
                return self.count('led_rays')  # analytic perception: no images to show
        handlers = {protocol.TRUTH: (truth_t, self.on_truth),
                    protocol.RUN_INFO: (run_info_t, self.on_run_info),
                    protocol.RUN_SUMMARY: (run_summary_t, self.on_summary),
                    protocol.HELLO: (hello_t, self.on_hello),
                    protocol.TICK: (tick_t, lambda m: self.count('tick'))}
        if channel in handlers:
            cls, fn = handlers[channel]
            return fn(self.decode(cls, data))
        self.foreign += 1
        return None

    # ---- the scene

    def on_run_info(self, info):
        # Repeated every simulated second: the first one builds the scene, also when the scene
        # was guessed from the truth before it (a viewer that joined late).
        if info is None or self.scene.known:
            return
        self.scene = Scene.from_run_info(info)
        self.log_scene()

    def log_scene(self):
        sc = self.scene
        self.scene_logged = True
        self.log('/tank', rr.ViewCoordinates.RIGHT_HAND_Z_DOWN, static=True)
        walls, surface = sc.tank_lines()
        self.log('/tank/walls', rr.LineStrips3D(walls, colors=[WALL], radii=[0.004]), static=True)
        self.log('/tank/surface', rr.LineStrips3D(surface, colors=[WATER], radii=[0.003]),
                 static=True)
        half = [0.5 * v for v in sc.hull_size_m]
        for r in sc.robots:
            base = '/tank/robots/R%d' % r.id
            label = 'R%d%s' % (r.id, ' leader' if r.role == 'leader' else '')
            self.log(base + '/hull', rr.Boxes3D(centers=[sc.hull_center_m], half_sizes=[half],
                                                colors=[r.color], labels=[label],
                                                fill_mode='solid'), static=True)
            self.log_leds(r.id, r.role == 'leader')
            self.log('/tank/trails/R%d' % r.id, rr.LineStrips3D([], colors=[r.color]),
                     static=True)
            for kind in ('dist_leader', 'dist_slot', 'depth'):
                self.log('/plots/%s/R%d' % (kind, r.id),
                         rr.SeriesLines(colors=[r.color], names=['R%d %s' % (r.id, r.name)]),
                         static=True)
            for fin in FINS:
                self.log('/plots/fins/R%d/%s' % (r.id, fin),
                         rr.SeriesLines(names=['R%d %s' % (r.id, fin)]), static=True)
            if r.follower:
                for q in ('bearing_deg', 'distance_m', 'heading_deg'):
                    self.log('/plots/estimate/R%d/%s/vision' % (r.id, q),
                             rr.SeriesLines(colors=[r.color], names=['vision ' + q]), static=True)
                    self.log('/plots/estimate/R%d/%s/truth' % (r.id, q),
                             rr.SeriesLines(colors=[(90, 90, 90)], names=['truth ' + q]),
                             static=True)

    def log_leds(self, rid, lit):
        self.leds_on[rid] = lit
        self.log('/tank/robots/R%d/leds' % rid,
                 rr.Points3D(self.scene.leds_m, colors=[LED_LIT if lit else LED_DARK],
                             radii=[0.009 if lit else 0.005]), static=True)

    # ---- ground truth

    def on_truth(self, m):
        if m is None or m.num_robots != len(m.robots):
            self.bad += m is not None
            return
        if not self.scene_logged:
            for r in m.robots:
                self.scene.robot(r.id)
            self.log_scene()
        t = self.at(m.utime)
        self.count('truth')
        self.truth = m
        sc = self.scene
        pos = {r.id: tuple(r.position) for r in m.robots}
        yaw = {r.id: r.yaw for r in m.robots}
        leaders = [r.id for r in sc.leaders() if r.id in pos]
        for r in m.robots:
            self.log('/tank/robots/R%d' % r.id,
                     rr.Transform3D(translation=pos[r.id],
                                    rotation=rr.RotationAxisAngle(axis=(0, 0, 1), radians=r.yaw)))
            if bool(r.leds_on) != self.leds_on.get(r.id):
                self.log_leds(r.id, bool(r.leds_on))
            tr = self.trail.setdefault(r.id, [])
            tr.append((t,) + pos[r.id])
            while tr and tr[0][0] < t - TRAIL_S:
                tr.pop(0)
            if t - self.trail_logged.get(r.id, -1e9) >= TRAIL_EVERY_S:
                self.trail_logged[r.id] = t
                self.log('/tank/trails/R%d' % r.id, rr.LineStrips3D([[p[1:] for p in tr]]))
        for f in sc.followers():
            if f.id not in pos or not leaders:
                continue
            lead = min(leaders, key=lambda i: math.dist(pos[i], pos[f.id]))
            self.log('/plots/dist_leader/R%d' % f.id, rr.Scalars(math.dist(pos[lead], pos[f.id])))
            if f.slot_lateral_m is not None:
                slot = slot_position(pos[lead], yaw[lead], f.slot_alpha_rad, f.slot_lateral_m)
                self.log('/tank/slots/R%d' % f.id,
                         rr.Points3D([slot], colors=[f.color], radii=[0.015]))
                self.log('/plots/dist_slot/R%d' % f.id,
                         rr.Scalars(math.hypot(pos[f.id][0] - slot[0], pos[f.id][1] - slot[1])))
        self.update_contacts(pos)

    def update_contacts(self, pos):
        ids = sorted(pos)
        now = set()
        for i, a in enumerate(ids):
            for b in ids[i + 1:]:
                if math.dist(pos[a], pos[b]) < CONTACT_M:
                    now.add((a, b))
        for a, b in sorted(now - self.contacts):
            self.log('/events', rr.TextLog('contact R%d-R%d begins (LED1s %.3f m apart)'
                                           % (a, b, math.dist(pos[a], pos[b])), level='WARN'))
        for a, b in sorted(self.contacts - now):
            self.log('/events', rr.TextLog('contact R%d-R%d ends' % (a, b), level='INFO'))
        self.contacts = now

    # ---- robots' channels

    def on_image(self, rid, m):
        if m is None or m.size != len(m.data) or m.width * m.height != m.size:
            self.bad += m is not None
            return
        self.at(m.utime)
        self.count('image')
        side = 'left' if m.camera == 0 else 'right'
        self.log('/cams/R%d/%s' % (rid, side),
                 rr.Image(bytes=upright(m.data), width=m.width, height=m.height, color_model='L',
                          datatype='u8'))

    def on_blobs(self, rid, m):
        if m is None:
            return
        self.at(m.utime)
        self.count('blobs')
        for cam, side in ((0, 'left'), (1, 'right')):
            bs = [b for b in m.blobs if b.camera == cam]
            roles = [self.roles.get(b.role, 'unused') for b in bs]
            labels = [role + (' L%d' % b.leader if role.startswith('led') or role == 'lone' else
                              ' (%s)' % self.reasons.get(b.reason, '?') if role == 'rejected' else '')
                      for b, role in zip(bs, roles)]
            self.log('/cams/R%d/%s/blobs' % (rid, side),
                     rr.Points2D([(b.u_px, b.v_px) for b in bs],
                                 colors=[BLOB_COLORS.get(r, (255, 255, 255)) for r in roles],
                                 radii=[max(2.0, math.sqrt(b.pixels)) for b in bs],
                                 labels=labels))

    def on_depth(self, rid, m):
        if m is None:
            return
        self.at(m.utime)
        self.count('depth')
        self.log('/plots/depth/R%d' % rid, rr.Scalars(m.depth_m))

    def on_fins(self, rid, m):
        if m is None:
            return
        self.at(m.utime)
        self.count('fins')
        for fin in FINS:
            self.log('/plots/fins/R%d/%s' % (rid, fin), rr.Scalars(getattr(m, fin + '_hz')))

    def on_estimate(self, rid, m):
        if m is None:
            return
        self.at(m.utime)
        self.count('estimate')
        base = '/plots/estimate/R%d' % rid
        if m.seen and m.leaders:
            o = m.leaders[0]
            self.log(base + '/bearing_deg/vision', rr.Scalars(math.degrees(o.bearing_rad)))
            if o.distance_m > 0:
                self.log(base + '/distance_m/vision', rr.Scalars(o.distance_m))
            if math.isfinite(o.heading_rad):
                self.log(base + '/heading_deg/vision', rr.Scalars(math.degrees(o.heading_rad)))
        truth = self.truth_relative(rid)
        if truth:
            b, d, h = truth
            self.log(base + '/bearing_deg/truth', rr.Scalars(math.degrees(b)))
            self.log(base + '/distance_m/truth', rr.Scalars(d))
            self.log(base + '/heading_deg/truth', rr.Scalars(math.degrees(h)))

    def truth_relative(self, rid):
        """Bearing, 3D distance and relative heading of the nearest leader, from the last truth."""
        if self.truth is None:
            return None
        pos = {r.id: r for r in self.truth.robots}
        me = pos.get(rid)
        leaders = [pos[r.id] for r in self.scene.leaders() if r.id in pos]
        if me is None or not leaders:
            return None
        lead = min(leaders, key=lambda r: math.dist(r.position, me.position))
        rel = in_robot_frame(me.position, me.yaw, lead.position)
        return (math.atan2(rel[1], rel[0]), math.dist(lead.position, me.position),
                wrap(lead.yaw - me.yaw))

    # ---- processes and the run's end

    def on_hello(self, m):
        if m is None:
            return
        key = (m.role, m.robot_id, m.pid)
        if key in self.hellos or self.t_last is None:
            return
        self.hellos.add(key)
        role = {hello_t.ROLE_SIM: 'sim', hello_t.ROLE_VISION: 'vision',
                hello_t.ROLE_CONTROLLER: 'controller'}.get(m.role, 'process')
        self.at(int(self.t_last * 1e6))
        self.log('/events', rr.TextLog('%s R%d (pid %d) announced itself' % (role, m.robot_id, m.pid),
                                       level='INFO'))

    def on_summary(self, m):
        if m is None:
            return
        self.summary = m
        for e in m.events:
            hit = EVENT_TIME.search(e)
            t = float(hit.group(1) or hit.group(2)) if hit else (self.t_last or 0.0)
            self.rec.set_time('sim', duration=t)
            self.log('/events', rr.TextLog(e, level='WARN'))
        for f in m.failed:
            self.rec.set_time('sim', duration=self.t_last or 0.0)
            self.log('/events', rr.TextLog('stopped answering: ' + f, level='ERROR'))
