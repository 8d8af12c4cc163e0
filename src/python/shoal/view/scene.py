"""What a run's SHOAL_RUN_INFO says about the tank and the robots: geometry for the 3D view, the
robots' roles and slots, and a colour for each."""
import math

import yaml

# Hull colours, one per robot (the leader first): distinct hues, so a screenshot tells them apart.
PALETTE = [(255, 140, 0), (230, 25, 75), (60, 180, 75), (0, 130, 200), (145, 30, 180),
           (70, 240, 240), (240, 50, 230), (210, 245, 60), (170, 110, 40), (128, 128, 0),
           (255, 215, 180), (0, 0, 128), (128, 0, 0), (170, 255, 195), (250, 190, 212)]
LED_LIT = (40, 120, 255)     # the Bluebots' blue LEDs
LED_DARK = (70, 70, 80)
WATER = (90, 160, 255)
WALL = (150, 150, 160)


class Robot:
    def __init__(self, rid, name, role, slot_alpha_rad=None, slot_lateral_m=None):
        self.id = rid
        self.name = name
        self.role = role              # 'leader' or 'follower'
        self.slot_alpha_rad = slot_alpha_rad
        self.slot_lateral_m = slot_lateral_m
        self.color = PALETTE[rid % len(PALETTE)]

    @property
    def follower(self):
        return self.role == 'follower'


class Scene:
    """Tank, robot model and robots of one run. Built from the run info, or guessed (no tank, every
    robot a follower without a slot) until the run info arrives."""

    def __init__(self, tank=None, robots=None, body=None, leds=None, name='', perception=''):
        self.tank = tank or {}
        self.robots = robots or []
        body = body or {}
        self.hull_size_m = (body.get('hull_length_m', 0.15), body.get('hull_width_m', 0.05),
                            body.get('hull_height_m', 0.08))
        self.hull_center_m = tuple(body.get('hull_center_m', (0.05, 0.0, 0.04)))
        leds = leds or {}
        self.leds_m = [tuple(leds.get(k, d)) for k, d in
                       (('led1_m', (0, 0, 0)), ('led2_m', (0, 0, 0.086)), ('led3_m', (0.086, 0, 0)))]
        self.name = name
        self.perception = perception
        self.known = bool(tank)

    @classmethod
    def from_run_info(cls, info):
        s = yaml.safe_load(info.scenario_yaml) or {}
        model = yaml.safe_load(info.robot_model_yaml) or {}
        robots = []
        for role, key in (('leader', 'leaders'), ('follower', 'followers')):
            for r in s.get(key) or []:
                ctrl = r.get('controller') or {}
                slot = ctrl.get('slot') or {}
                alpha = lateral = None
                if role == 'follower':
                    alpha = math.radians(float(slot.get('alpha_deg', 90.0)))
                    lateral = float(slot.get('lateral_m', 0.2))
                robots.append(Robot(len(robots), r.get('name', 'R%d' % len(robots)), role,
                                    alpha, lateral))
        return cls(s.get('tank') or {}, robots, model.get('body'), model.get('leds'),
                   info.scenario_name, info.perception)

    def robot(self, rid):
        while len(self.robots) <= rid:  # a robot the run info did not name (yet)
            self.robots.append(Robot(len(self.robots), 'R%d' % len(self.robots), 'follower'))
        return self.robots[rid]

    def leaders(self):
        return [r for r in self.robots if r.role == 'leader']

    def followers(self):
        return [r for r in self.robots if r.follower]

    def tank_lines(self):
        """The tank's outline as line strips in the world frame (z down): the water surface,
        the bottom and a few verticals; plus a grid on the surface every 0.5 m."""
        depth = float(self.tank.get('depth_m', 2.0))
        strips, surface = [], []
        if self.tank.get('type', 'cylinder') == 'box':
            hx, hy = 0.5 * float(self.tank.get('length_m', 6.0)), 0.5 * float(self.tank.get('width_m', 3.0))
            ring = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy), (-hx, -hy)]
            corners = ring[:4]
            inside = lambda x, y: abs(x) <= hx and abs(y) <= hy
            extent = max(hx, hy)
        else:
            rad = 0.5 * float(self.tank.get('diameter_m', 6.0))
            ring = [(rad * math.cos(a), rad * math.sin(a))
                    for a in (2 * math.pi * k / 96 for k in range(97))]
            corners = [(rad * math.cos(a), rad * math.sin(a)) for a in
                       (2 * math.pi * k / 8 for k in range(8))]
            inside = lambda x, y: math.hypot(x, y) <= rad
            extent = rad
        surface.append([(x, y, 0.0) for x, y in ring])
        strips.append([(x, y, depth) for x, y in ring])
        for x, y in corners:
            strips.append([(x, y, 0.0), (x, y, depth)])
        k = 0.5
        g = -math.floor(extent / k) * k
        while g <= extent:
            for axis in (0, 1):
                pts = []
                for i in range(97):
                    u = -extent + 2 * extent * i / 96
                    x, y = (g, u) if axis == 0 else (u, g)
                    if inside(x, y):
                        pts.append((x, y, 0.0))
                if len(pts) > 1:
                    surface.append(pts)
            g += k
        return strips, surface


def slot_position(leader_pos, leader_yaw, alpha_rad, lateral_m):
    """The follower's target: lateral_m from the leader's LED1 at alpha from its heading, at the
    leader's depth (as shoal-log metrics computes it)."""
    a = leader_yaw + alpha_rad
    return (leader_pos[0] + lateral_m * math.cos(a), leader_pos[1] + lateral_m * math.sin(a),
            leader_pos[2])


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def in_robot_frame(me_pos, me_yaw, p):
    """p (world) in the robot frame of a robot at me_pos with yaw me_yaw (x forward, y right)."""
    dx, dy, dz = p[0] - me_pos[0], p[1] - me_pos[1], p[2] - me_pos[2]
    c, s = math.cos(me_yaw), math.sin(me_yaw)
    return (c * dx + s * dy, -s * dx + c * dy, dz)
