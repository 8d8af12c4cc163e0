"""shoal.gym: Follow-v0 and FormationEnv pass Gymnasium's and PettingZoo's API checks, the same
seed gives the same episode bit for bit, vector environments (sync and async) agree with one
environment, and the shipped controller as a policy reproduces shoal-sim's own trial."""
import os
import pathlib

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test

import shoal.gym
from shoal import sim

SRC = pathlib.Path(os.environ.get("SHOAL_SOURCE_DIR", ".")).resolve()


def episode(env, seed, steps, action_seed=0):
    """Observations and rewards of `steps` steps of seeded random actions."""
    rng = np.random.default_rng(action_seed)
    obs, _ = env.reset(seed=seed)
    out, rewards = [np.copy(obs)], []
    for _ in range(steps):
        a = rng.uniform(0, env.action_space.high).astype(np.float32)
        obs, r, term, trunc, _ = env.step(a)
        out.append(np.copy(obs))
        rewards.append(r)
        if term or trunc:
            break
    return np.array(out), np.array(rewards)


def test_registered_and_checked():
    assert "shoal/Follow-v0" in gymnasium.registry
    env = gymnasium.make("shoal/Follow-v0")
    check_env(env.unwrapped, skip_render_check=True)
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.float32 and obs.shape == (8,) and env.observation_space.contains(obs)
    assert obs[0] == 1.0  # the 5.1 leader is in view at the start of trial 1
    assert set(info) >= {"time_s", "slot_distance_m", "leader_distance_m", "contact"}
    assert env.action_space.high.tolist() == pytest.approx(list(env.unwrapped.sim.fin_max_hz))


@pytest.mark.parametrize("setup", sorted(shoal.gym.follow.SETUPS))
def test_every_setup_runs(setup):
    env = gymnasium.make("shoal/Follow-v0", setup=setup, duration_s=20)
    obs, _ = env.reset(seed=0)
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(np.zeros(4, np.float32))
        steps += 1
        assert np.isfinite(r) and env.observation_space.contains(obs)
        if term or trunc:
            break
    assert trunc and info["time_s"] == pytest.approx(20, abs=0.6) and steps > 10


def test_same_seed_same_episode():
    a = gymnasium.make("shoal/Follow-v0")
    b = gymnasium.make("shoal/Follow-v0")
    oa, ra = episode(a, 7, 300)
    ob, rb = episode(b, 7, 300)
    assert oa.tobytes() == ob.tobytes() and ra.tobytes() == rb.tobytes()
    oc, _ = episode(a, 8, 300)  # reset again, another seed: another episode
    assert oc.shape != oa.shape or oc.tobytes() != oa.tobytes()
    od, rd = episode(a, 7, 300)  # and back: the first one again
    assert od.tobytes() == oa.tobytes() and rd.tobytes() == ra.tobytes()


def test_shipped_controller_is_shoal_sims_trial():
    env = gymnasium.make("shoal/Follow-v0")
    policy = shoal.gym.ShippedController(env)
    obs, _ = env.reset(seed=2)
    policy.reset()
    distances = []
    while True:
        obs, r, term, trunc, info = env.step(policy(obs))
        distances.append(info["leader_distance_m"])
        if term or trunc:
            break
    ref = sim.Sim(str(SRC / "config/scenarios/5_1_outside_tanh.yaml"), seed=2,
                  perception="analytic")
    assert env.unwrapped.sim.state_hash() == ref.run()["final_hash"]
    assert abs(np.mean(distances[-200:]) - 0.2) < 0.05  # it holds its 0.2 m slot


def test_rendered_with_images():
    env = gymnasium.make("shoal/Follow-v0", perception="rendered", images=True, duration_s=4)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    w, h = env.unwrapped.sim.image_size
    assert obs["left"].shape == (h, w) and obs["left"].dtype == np.uint8
    assert obs["left"].max() > obs["left"].min()
    assert env.observation_space.contains(obs)
    with pytest.raises(ValueError, match="rendered"):
        gymnasium.make("shoal/Follow-v0", images=True)
    with pytest.raises(ValueError, match="setup"):
        gymnasium.make("shoal/Follow-v0", setup="6.1_nonexistent")


def test_vector_sync_and_async_agree():
    make = [lambda: gymnasium.make("shoal/Follow-v0", duration_s=30)] * 2
    seeds = [3, 4]
    results = []
    for cls in (gymnasium.vector.SyncVectorEnv, gymnasium.vector.AsyncVectorEnv):
        venv = cls(make)
        obs, _ = venv.reset(seed=seeds)
        rng = np.random.default_rng(0)
        trace = [obs.copy()]
        for _ in range(40):
            a = rng.uniform(0, venv.single_action_space.high, size=(2, 4)).astype(np.float32)
            obs, r, term, trunc, _ = venv.step(a)
            trace += [obs.copy(), r.copy()]
        venv.close()
        results.append(trace)
    assert all(np.array_equal(x, y) for x, y in zip(*results))
    single, _ = episode(gymnasium.make("shoal/Follow-v0", duration_s=30), 3, 0)
    assert np.array_equal(results[0][0][0], single[0])


def test_formation_env():
    env = shoal.gym.FormationEnv()
    parallel_api_test(env, num_cycles=200)
    env = shoal.gym.FormationEnv(duration_s=5)
    obs, infos = env.reset(seed=0)
    assert sorted(obs) == sorted(env.possible_agents) and len(env.possible_agents) == 6
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        obs, rewards, terms, truncs, infos = env.step(actions)
    assert all(truncs.values())


def test_formation_same_seed_same_episode():
    def run(seed):
        env = shoal.gym.FormationEnv(duration_s=20)
        obs, _ = env.reset(seed=seed)
        rng = np.random.default_rng(0)
        trace = []
        while env.agents:
            actions = {a: rng.uniform(0, env.action_space(a).high).astype(np.float32)
                       for a in env.agents}
            obs, rewards, _, _, _ = env.step(actions)
            trace += [obs[a].tobytes() for a in sorted(obs)]
            trace += [np.float64(rewards[a]).tobytes() for a in sorted(rewards)]
        return trace
    assert run(5) == run(5)
    assert run(5) != run(6)


def test_a_follower_nosing_into_the_wall_is_terminated():
    """Full caudal and nothing else takes the follower straight into the tank's wall, nose first:
    the episode ends with its hull within 0.05 m of the wall, where its LED1 (at the hull's upper
    rear) is still more than 0.10 m from it (the rule before counted LED1: such a follower
    pressed on against the wall until the episode's end)."""
    env = gymnasium.make("shoal/Follow-v0")
    env.reset(seed=4)
    u = env.unwrapped
    high = env.action_space.high
    action = np.array([high[0], 0, 0, 0], np.float32)
    for _ in range(2000):
        _, reward, term, trunc, info = env.step(action)
        if term or trunc:
            break
    assert term and not trunc and info["outside"] and reward < -5
    truth = u.sim.truth()
    wall, floor = u._scoring.judge.clearance(truth, u.follower)
    assert -0.005 < wall < shoal.gym.common.WALL_MARGIN_M and floor > 0.05
    x, y, _ = truth["position_m"][u.follower]
    assert u.sim.tank["diameter_m"] / 2 - np.hypot(x, y) > 0.10
