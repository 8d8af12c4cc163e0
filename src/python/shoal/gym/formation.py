"""FormationEnv: N followers round one open-loop leader, each a PettingZoo agent.

By default the paper's 5.2 hexagon (config/scenarios/5_2_hexagon.yaml): six followers at 60
degree steps, 0.5 m from a circling leader. Agents are the followers' names. Every follower
perceives and acts at the same stops: the environment runs the scenario with one perception
clock (random_phase and jitter off), so that a parallel step is one cycle for every agent.
Observations, actions, rewards and terminations are each agent's as in shoal/Follow-v0
(shoal.gym.follow); a contact counts with the leader. An agent that terminates leaves the agent
list with its fins stopped; truncation is the scenario's duration for all.
"""
import functools

import numpy as np
from pettingzoo import ParallelEnv

from . import common
from shoal import sim as _sim

SYNC_CLOCKS = ("perception.random_phase=false", "perception.jitter_frac=0")


class FormationEnv(ParallelEnv):
    metadata = {"name": "shoal_formation_v0", "render_modes": []}

    def __init__(self, scenario="5_2_hexagon", perception="analytic", images=False, profile=None,
                 set=(), duration_s=None, contact_penalty=1.0, terminal_penalty=10.0,
                 lost_m=None):
        if images and perception != "rendered":
            raise ValueError("images=True needs perception=\"rendered\"")
        sets = list(SYNC_CLOCKS) + list(set) + ([f"duration_s={duration_s}"] if duration_s else [])
        probe = common.make_sim(scenario, 0, perception, profile, sets, [])
        followers = [r for r in probe.robots if r["role"] == "follower"]
        if not followers:
            raise ValueError(f"{scenario}: no followers")
        self._ids = {r["name"]: r["id"] for r in followers}
        self.possible_agents = list(self._ids)
        self.agents = []
        self._sim = common.make_sim(scenario, 0, perception, profile, sets, self._ids.values())
        self.leader = next(r["id"] for r in self._sim.robots if r["role"] == "leader")
        self._scoring = common.Scoring(self._sim, self.leader, contact_penalty, terminal_penalty,
                                       lost_m)
        self._images = images
        self._action_space = common.fin_space(self._sim)
        self._high = self._action_space.high.astype(np.float64)
        self._obs_space = common.observation_space(self._sim, images)
        self._vision = {}
        self.render_mode = None

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return self._obs_space

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return self._action_space

    @property
    def sim(self):
        return self._sim

    def reset(self, seed=None, options=None):
        if seed is None:
            seed = int(np.random.default_rng().integers(0, 2**31 - 1))
        self._sim.reset(seed)
        self.agents = list(self.possible_agents)
        self._vision = {a: _sim.Vision(self._sim, self._ids[a]) for a in self.agents}
        stop = self._sim.step()
        obs = self._observe(stop)
        truth = self._sim.truth()
        infos = {a: self._scoring.info(truth, self._ids[a], stop.time_s) for a in self.agents}
        return obs, infos

    def step(self, actions):
        for agent in self.agents:
            common.set_fins(self._sim, self._ids[agent], actions[agent], self._high)
        stop = self._sim.step()
        truth = self._sim.truth()
        time_s = stop.time_s if stop is not None else self._sim.time_s
        obs = self._observe(stop) if stop is not None else dict(self._last_obs)
        rewards, terms, truncs, infos = {}, {}, {}, {}
        for agent in self.agents:
            info = self._scoring.info(truth, self._ids[agent], time_s)
            if stop is None:
                reward, term = self._scoring.reward(info), False
            else:
                reward, term = self._scoring.score(info)
            rewards[agent], terms[agent], truncs[agent], infos[agent] = (
                reward, term, stop is None, info)
        obs = {a: obs[a] for a in self.agents}
        if stop is not None:
            for agent in self.agents:
                if terms[agent]:  # it has left the formation: fins off from here on
                    self._sim.set_fins(self._ids[agent], 0.0, 0.0, 0.0, 0.0)
        self.agents = [a for a in self.agents if not (terms[a] or truncs[a])]
        return obs, rewards, terms, truncs, infos

    def _observe(self, stop):
        due = stop.inputs
        missing = [a for a in self.agents if self._ids[a] not in due]
        if missing:
            raise RuntimeError(f"followers {missing} not due with the others: FormationEnv needs "
                               "one perception clock (do not set perception.random_phase or "
                               "jitter_frac)")
        obs = {a: common.observe(self._vision[a], due[self._ids[a]], self._images)
               for a in self.agents}
        self._last_obs = obs
        return obs
