"""What the environments share: where the scenarios are, the observation a robot's vision and
depth sensor give, the slot, contact and tank tests behind rewards and terminations."""
import math
import os
import pathlib

import numpy as np
from gymnasium import spaces

from shoal import sim as _sim

# The observation vector: the nearest leader as the vision reports it, then the depth sensor.
OBS_FIELDS = ("seen", "bearing_rad", "pitch_rad", "distance_m", "heading_rad",
              "distance_valid", "heading_valid", "depth_m")
_LOW = np.array([0, -math.pi, -math.pi / 2, 0, -math.pi, 0, 0, -1], np.float32)
_HIGH = np.array([1, math.pi, math.pi / 2, np.inf, math.pi, 1, 1, np.inf], np.float32)

CONTACT_M = 0.10      # LED1 to LED1, as the validation counts a contact
# A follower whose hull comes this close to the tank's wall or floor is about to hit it: it has
# left the formation. Measured from the hull's box, not from LED1 (at the hull's upper rear): a
# robot nosing into the wall has its LED1 0.125 m from it.
WALL_MARGIN_M = 0.05


def source_dir():
    """The source tree: $SHOAL_SOURCE_DIR, else the one this build was made from."""
    if os.environ.get("SHOAL_SOURCE_DIR"):
        return pathlib.Path(os.environ["SHOAL_SOURCE_DIR"])
    try:
        from shoal import _build
        return pathlib.Path(_build.SOURCE_DIR)
    except ImportError:
        here = pathlib.Path(__file__).resolve().parents[3]  # run from src/python/shoal/gym
        if (here / "config" / "scenarios").is_dir():
            return here
        raise RuntimeError("shoal.gym: no source tree known: set SHOAL_SOURCE_DIR, or give "
                           "scenario= a path") from None


def scenario_path(name_or_path):
    p = pathlib.Path(name_or_path)
    if p.suffix == ".yaml" or "/" in str(name_or_path):
        return str(p)
    return str(source_dir() / "config" / "scenarios" / f"{name_or_path}.yaml")


def vision_space():
    return spaces.Box(_LOW, _HIGH, dtype=np.float32)


def fin_space(s):
    return spaces.Box(np.zeros(4, np.float32), np.array(s.fin_max_hz, np.float32), dtype=np.float32)


def image_spaces(s):
    w, h = s.image_size
    box = spaces.Box(0, 255, (h, w), np.uint8)
    return {"left": box, "right": box}


def observation_space(s, images):
    """The vision vector, or with images a Dict of it and the two camera images."""
    if images:
        return spaces.Dict({"vision": vision_space(), **image_spaces(s)})
    return vision_space()


def set_fins(s, rid, action, high):
    """An action, clipped to the fins' ranges, as robot rid's command until its next stop."""
    a = np.clip(np.asarray(action, dtype=np.float64), 0.0, high)
    s.set_fins(rid, a[0], a[1], a[2], a[3])


def observe(vision, inputs, images):
    """The follower's observation at one of its stops."""
    v = vision.observe(inputs)
    if not images:
        return v
    return {"vision": v, "left": inputs.left.copy(), "right": inputs.right.copy()}


class Judge:
    """Slot distance, contacts and the tank's bounds, from the engine's truth."""

    def __init__(self, s, leader_id):
        self.leader = leader_id
        self.slot = {r["id"]: (r["slot_alpha_rad"], r["slot_lateral_m"])
                     for r in s.robots if r["role"] == "follower"}
        t = s.tank
        self.depth_m = t["depth_m"]
        self.box = t["type"] == "box"
        self.half = ((t["length_m"] / 2, t["width_m"] / 2) if self.box
                     else (t["diameter_m"] / 2, t["diameter_m"] / 2))
        h = s.hull
        self.hull_center = h["center_m"]
        self.hull_half = (h["length_m"] / 2, h["width_m"] / 2, h["height_m"] / 2)

    def clearance(self, truth, rid):
        """How far robot rid's hull (the upright box the physics collides) is from the tank's
        wall and from its floor, m: its nearest corner's distance to the wall, its bottom's to
        the floor."""
        x, y, z = truth["position_m"][rid]
        yaw = truth["yaw_rad"][rid]
        c, s = math.cos(yaw), math.sin(yaw)
        cx, cy, cz = self.hull_center
        px, py = x + c * cx - s * cy, y + s * cx + c * cy
        hl, hw, hh = self.hull_half
        if self.box:
            wall = min(self.half[0] - abs(px) - hl * abs(c) - hw * abs(s),
                       self.half[1] - abs(py) - hl * abs(s) - hw * abs(c))
        else:
            pu, pv = px * c + py * s, py * c - px * s
            far2 = px * px + py * py + hl * hl + hw * hw + 2 * (hl * abs(pu) + hw * abs(pv))
            wall = self.half[0] - math.sqrt(far2)
        return wall, self.depth_m - (z + cz + hh)

    def measure(self, truth, rid):
        """(slot distance, leader distance, in contact, outside the tank) of follower rid."""
        pos = truth["position_m"]
        lead, me = pos[self.leader], pos[rid]
        a = truth["yaw_rad"][self.leader] + self.slot[rid][0]
        lateral = self.slot[rid][1]
        dx = lead[0] + lateral * math.cos(a) - me[0]
        dy = lead[1] + lateral * math.sin(a) - me[1]
        slot_d = math.hypot(dx, dy)
        lead_d = math.dist(lead, me)
        wall, floor = self.clearance(truth, rid)
        out = wall < WALL_MARGIN_M or floor < WALL_MARGIN_M
        return slot_d, lead_d, lead_d < CONTACT_M, out


class Scoring:
    """Each follower's step as the environments score it (shoal/Follow-v0's docstring): its info,
    reward and termination from the engine's truth."""

    def __init__(self, s, leader_id, contact_penalty, terminal_penalty, lost_m):
        self.judge = Judge(s, leader_id)
        self.contact_penalty = contact_penalty
        self.terminal_penalty = terminal_penalty
        self.lost_m = lost_m

    def info(self, truth, rid, time_s):
        slot_d, lead_d, contact, outside = self.judge.measure(truth, rid)
        return {"time_s": time_s, "slot_distance_m": slot_d, "leader_distance_m": lead_d,
                "contact": contact, "outside": outside}

    def reward(self, info):
        return -info["slot_distance_m"] - (self.contact_penalty if info["contact"] else 0.0)

    def score(self, info):
        """(reward, terminated) of a step that reached a new stop."""
        lost = self.lost_m is not None and info["leader_distance_m"] > self.lost_m
        terminated = info["outside"] or lost
        reward = self.reward(info) - (self.terminal_penalty if terminated else 0.0)
        return reward, terminated


def make_sim(scenario, seed, perception, profile, sets, external):
    return _sim.Sim(scenario_path(scenario), seed=seed, perception=perception, profile=profile,
                    set=list(sets), external=list(external))
