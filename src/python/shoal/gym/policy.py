"""The shipped controller as a policy: shoal's own controller node (shoal.sim.Controller), fed
the same inputs and estimate as the environment's observation came from. A baseline to compare a
learnt policy with, and (with `set=` overrides on the environment) a controller to tune.

    env = gymnasium.make("shoal/Follow-v0")
    policy = ShippedController(env)
    obs, info = env.reset(seed=0)
    policy.reset()
    obs, reward, terminated, truncated, info = env.step(policy(obs))
"""
import numpy as np

from shoal import sim as _sim


class ShippedController:
    def __init__(self, env):
        self.env = env.unwrapped
        self._controller = None

    def reset(self):
        """A fresh controller for the episode that env.reset() began."""
        self._controller = _sim.Controller(self.env.sim, self.env.follower)

    def __call__(self, obs=None):
        if self._controller is None:
            self.reset()
        fins = self._controller.step(self.env.inputs, self.env.vision.last())
        return np.asarray(fins)  # float64: the controller's own numbers, bit for bit
