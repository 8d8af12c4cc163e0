"""shoal/Follow-v0: one follower holds its slot beside an open-loop leader.

The scenario is one of the paper's leader-follower set-ups (`setup`, below); its leader swims its
open-loop script with shoal's own controller and the follower is the agent. One step is one of the
follower's perception cycles (the scenario's period, 0.5 s in 5.1): the action's fin frequencies
hold until the next.

Observation: float32 [seen, bearing_rad, pitch_rad, distance_m, heading_rad, distance_valid,
heading_valid, depth_m], the nearest leader as the follower's own vision reports it (zeros and
flags 0 where it has no reading) and its depth sensor. With images=True (rendered perception), a
Dict {"vision": that vector, "left", "right": the two camera images, (height, width) uint8}.

Action: float32 [caudal_hz, pectoral_left_hz, pectoral_right_hz, dorsal_hz], each within 0 and the
robot's maximum (config/bluebot.yaml); values outside are clipped.

Reward per step: -(horizontal distance of the follower's LED1 to its slot, m) - contact_penalty
while within 0.10 m of the leader (LED1 to LED1, the validation's contact).
Terminated: the follower's hull (the box the physics collides, not LED1) comes within 0.05 m of
the tank's wall or floor, or (lost_m set) the follower is farther than lost_m from the leader;
reward -terminal_penalty that step.
Truncated: the scenario's duration (duration_s) has passed.

info: time_s, slot_distance_m, leader_distance_m, contact.
"""
import gymnasium
import numpy as np

from . import common
from shoal import sim as _sim

# The paper's leader-follower set-ups: scenario, follower id.
SETUPS = {
    "5.1_outside": ("5_1_outside_tanh", 1),
    "5.1_inside": ("5_1_inside_tanh", 1),
    "4.1_side_by_side": ("4_1_side_by_side", 1),
    "4.2_circle_inside": ("4_2_circle_inside", 1),
    "4.2_circle_outside": ("4_2_circle_outside", 1),
}


class FollowEnv(gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, setup="5.1_outside", perception="analytic", images=False, scenario=None,
                 follower=None, profile=None, set=(), duration_s=None, contact_penalty=1.0,
                 terminal_penalty=10.0, lost_m=None):
        if scenario is None:
            if setup not in SETUPS:
                raise ValueError(f"setup {setup!r}: one of {', '.join(SETUPS)}")
            scenario, default_follower = SETUPS[setup]
            follower = default_follower if follower is None else follower
        elif follower is None:
            raise ValueError("scenario= needs follower= (the agent's robot id)")
        if images and perception != "rendered":
            raise ValueError("images=True needs perception=\"rendered\"")
        sets = list(set) + ([f"duration_s={duration_s}"] if duration_s else [])
        self._sim = common.make_sim(scenario, 0, perception, profile, sets, [follower])
        robots = self._sim.robots
        if robots[follower]["role"] != "follower":
            raise ValueError(f"robot {follower} of {scenario} is not a follower")
        self.follower = follower
        self.leader = next(r["id"] for r in robots if r["role"] == "leader")
        self._images = images
        self._scoring = common.Scoring(self._sim, self.leader, contact_penalty, terminal_penalty,
                                       lost_m)
        self._vision = None
        self._inputs = None
        self._last_obs = None
        self.action_space = common.fin_space(self._sim)
        self._high = self.action_space.high.astype(np.float64)
        self.observation_space = common.observation_space(self._sim, images)

    @property
    def sim(self):
        """The engine (shoal.sim.Sim) behind the environment."""
        return self._sim

    @property
    def vision(self):
        """The follower's vision node this episode (shoal.sim.Vision; .last() its estimate)."""
        return self._vision

    @property
    def inputs(self):
        """The follower's inputs at its last stop (shoal.sim.RobotInputs)."""
        return self._inputs

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        # A seed given is the scenario's seed (the same trial as `shoal-sim --seed`); none
        # draws one from the environment's generator.
        trial = seed if seed is not None else int(self.np_random.integers(0, 2**31 - 1))
        self._sim.reset(trial)
        self._vision = _sim.Vision(self._sim, self.follower)
        stop = self._sim.step()
        self._inputs = stop.inputs[self.follower]
        obs = common.observe(self._vision, self._inputs, self._images)
        self._last_obs = obs
        return obs, self._info(stop.time_s)

    def step(self, action):
        common.set_fins(self._sim, self.follower, action, self._high)
        stop = self._sim.step()
        if stop is None:
            info = self._info(self._sim.time_s)
            return self._last_obs, self._scoring.reward(info), False, True, info
        self._inputs = stop.inputs[self.follower]
        obs = common.observe(self._vision, self._inputs, self._images)
        self._last_obs = obs
        info = self._info(stop.time_s)
        reward, terminated = self._scoring.score(info)
        return obs, reward, terminated, False, info

    def _info(self, time_s):
        return self._scoring.info(self._sim.truth(), self.follower, time_s)
