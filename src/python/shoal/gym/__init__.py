"""Gymnasium and PettingZoo environments on shoal's engine (shoal.sim), registered on import.

  shoal/Follow-v0   (gymnasium.make): one follower learns to hold its slot beside an open-loop
                    leader, observing what its own vision reports (FollowEnv, follow.py)
  FormationEnv      a PettingZoo ParallelEnv: N followers round one leader, the hexagon by
                    default, each an agent (formation.py)

Both observe through the robot's own vision (shoal.sim.Vision), fed by the LED rays (analytic
perception, the default) or by the two rendered fisheye images (perception="rendered").
"""
import gymnasium

from .follow import FollowEnv
from .formation import FormationEnv
from .policy import ShippedController

__all__ = ["FollowEnv", "FormationEnv", "ShippedController"]

if "shoal/Follow-v0" not in gymnasium.registry:
    gymnasium.register(id="shoal/Follow-v0", entry_point="shoal.gym.follow:FollowEnv")
