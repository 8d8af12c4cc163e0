"""shoal.sim, the engine as a Python extension: run() gives the bits of shoal-sim --in-process,
a Python loop over shoal.sim.Vision and Controller reproduces run() bit for bit (analytic and
rendered), external robots' inputs are what the engine made, and bad input raises the command
line's error text."""
import os
import pathlib
import subprocess

import lcm
import numpy as np
import pytest

from shoal import protocol, run_info_t, sim

SRC = pathlib.Path(os.environ.get("SHOAL_SOURCE_DIR", ".")).resolve()
BIN = pathlib.Path(os.environ.get("SHOAL_BIN_DIR", "build/bin"))
TANH = str(SRC / "config/scenarios/5_1_outside_tanh.yaml")
HEXAGON = str(SRC / "config/scenarios/5_2_hexagon.yaml")


def events(path):
    """(channel, data) of every event but the run summary (it carries the wall time); the run
    info decoded, without the version (the extension and shoal-sim may be builds of different
    commits)."""
    out = []
    for e in lcm.EventLog(str(path), "r"):
        if e.channel == protocol.RUN_SUMMARY:
            continue
        if e.channel == protocol.RUN_INFO:
            info = run_info_t.decode(e.data)
            info.version = ""
            out.append((e.channel, info.encode()))
        else:
            out.append((e.channel, e.data))
    return out


def python_loop(s):
    """Every robot external, driven by shoal's own nodes from Python."""
    vision = {r["id"]: sim.Vision(s, r["id"]) for r in s.robots if r["role"] == "follower"}
    control = {r["id"]: sim.Controller(s, r["id"]) for r in s.robots}
    stops = 0
    while (stop := s.step()) is not None:
        stops += 1
        for rid, inputs in stop.inputs.items():
            estimate = vision[rid].process(inputs) if rid in vision else None
            s.set_fins(rid, *control[rid].step(inputs, estimate))
    return stops


def test_run_is_shoal_sim_in_process(tmp_path):
    cli, py = tmp_path / "cli.lcmlog", tmp_path / "py.lcmlog"
    subprocess.run([str(BIN / "shoal-sim"), "--scenario", TANH, "--seed", "3", "--perception",
                    "analytic", "--in-process", "--quiet", "--duration", "120", "--log", str(cli)],
                   check=True, stdout=subprocess.DEVNULL)
    s = sim.Sim(TANH, seed=3, perception="analytic")
    stats = s.run(120.0, log=str(py))
    assert stats["ticks"] > 400
    assert events(py) == events(cli)
    assert s.time_s == pytest.approx(120.0, abs=0.5)


@pytest.mark.parametrize("scenario,perception,duration", [
    (TANH, "analytic", 200.0), (HEXAGON, "analytic", 60.0), (HEXAGON, "rendered", 8.0)])
def test_python_loop_reproduces_run(scenario, perception, duration):
    ours = sim.Sim(scenario, seed=5, perception=perception,
                   set=[f"duration_s={duration}"])
    stats = ours.run()
    external = [r["id"] for r in ours.robots]
    theirs = sim.Sim(scenario, seed=5, perception=perception, set=[f"duration_s={duration}"],
                     external=external)
    stops = python_loop(theirs)
    assert stops == stats["ticks"]
    assert theirs.stats()["final_hash"] == stats["final_hash"]
    a, b = ours.truth(), theirs.truth()
    assert a.tobytes() == b.tobytes()
    # ... and the seed matters: another seed ends elsewhere.
    other = sim.Sim(scenario, seed=6, perception=perception, set=[f"duration_s={duration}"])
    assert other.run()["final_hash"] != stats["final_hash"]


def test_external_inputs_rendered():
    s = sim.Sim(HEXAGON, seed=0, perception="rendered", set=["duration_s=2"], external=[1])
    width, height = s.image_size
    stop = s.step()
    assert list(stop.inputs) == [1]
    inputs = stop.inputs[1]
    assert inputs.left.shape == (height, width) and inputs.left.dtype == np.uint8
    assert inputs.right.shape == (height, width)
    assert inputs.left.flags.owndata and inputs.left.flags.writeable  # rendered into, no copy
    assert inputs.left.max() > inputs.left.min()  # an image, not a blank buffer
    assert 0.9 < inputs.depth_m < 1.1 and inputs.rays is None
    images = inputs.left.copy()
    s.set_fins(1, 0.0, 0.0, 0.0, 0.0)
    second = s.step().inputs[1]
    assert not np.shares_memory(second.left, inputs.left)
    assert np.array_equal(inputs.left, images)  # the next stop did not write over it


def test_external_inputs_analytic_and_reset():
    s = sim.Sim(TANH, seed=2, perception="analytic", external=[1])
    first = s.step()
    rays = first.inputs[1].rays
    assert rays.ndim == 2 and rays.shape[1] == 3
    assert np.allclose(np.linalg.norm(rays, axis=1), 1.0)
    truth0 = s.truth()
    assert truth0["id"].tolist() == [0, 1]
    s.set_fins(1, 2.0, 0.0, 0.0, 0.0)
    for _ in range(50):
        stop = s.step()
        s.set_fins(1, 2.0, 0.0, 0.0, 0.0)
    assert s.time_s > 5.0
    s.reset()
    assert s.time_s == 0.0
    again = s.step()
    assert np.array_equal(again.inputs[1].rays, rays)
    assert s.truth().tobytes() == truth0.tobytes()


def test_external_leader_keeps_its_command():
    """A robot's command holds between its stops; an external leader left at zero drifts."""
    s = sim.Sim(TANH, seed=1, perception="analytic", set=["duration_s=30"], external=[0])
    start = s.truth()["position_m"][0].copy()
    while (stop := s.step()) is not None:
        for rid in stop.inputs:
            s.set_fins(rid, 0.0, 0.0, 0.0, 0.0)
    moved = np.linalg.norm(s.truth()["position_m"][0][:2] - start[:2])
    assert moved < 0.05  # no thrust: it stays (buoyancy lifts it only)


def test_errors_as_the_command_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    text = pathlib.Path(TANH).read_text().replace("duration_s: 500", "duration_s: soon")
    assert text != pathlib.Path(TANH).read_text()
    bad.write_text(text.replace("robot_model: ../bluebot.yaml",
                                f"robot_model: {SRC / 'config/bluebot.yaml'}"))
    with pytest.raises(sim.ConfigError) as e:
        sim.Sim(str(bad))
    line = next(i for i, t in enumerate(bad.read_text().splitlines(), 1) if "soon" in t)
    assert f"{bad}:{line}" in str(e.value) and "duration_s" in str(e.value)
    cli = subprocess.run([str(BIN / "shoal-sim"), "--scenario", str(bad), "--in-process"],
                         capture_output=True, text=True)
    assert cli.returncode != 0 and str(e.value) in cli.stderr
    with pytest.raises(sim.ConfigError, match="followers.0.controller.slot.lateral_m"):
        sim.Sim(TANH, set=["followers.0.controller.slot.lateral_m=abc"])
    with pytest.raises(sim.ConfigError, match="no_such_profile"):
        sim.Sim(TANH, profile="no_such_profile")
    with pytest.raises(ValueError, match="perception"):
        sim.Sim(TANH, perception="photographic")
    with pytest.raises(ValueError, match="external robot 7"):
        sim.Sim(TANH, external=[7])
    s = sim.Sim(TANH, external=[1])
    with pytest.raises(ValueError, match="external"):
        s.run()
    s.step()
    with pytest.raises(ValueError, match="not external"):
        s.set_fins(0, 1.0, 0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="leader"):
        sim.Vision(s, 0)


def test_profile_and_sets_apply():
    plain = sim.Sim(TANH, seed=4)
    moved = sim.Sim(TANH, seed=4, profile="reference",
                    set=["followers.0.controller.slot.lateral_m=0.3"])
    assert "lateral_m: 0.3" in moved.scenario_text
    assert plain.scenario_text != moved.scenario_text
