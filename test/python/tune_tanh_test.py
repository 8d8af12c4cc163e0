"""examples/python/tune_tanh.py: a tiny CMA-ES run prints its table and writes its JSON, the same
--seed gives the same JSON (in one process or a pool), the parameters it calls the shipped
defaults are the shipped ones, and bad flags fail with a message."""
import importlib.util
import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

from shoal import sim

SRC = pathlib.Path(os.environ.get("SHOAL_SOURCE_DIR", ".")).resolve()
SCRIPT = SRC / "examples/python/tune_tanh.py"
TINY = ["--budget", "8", "--train-seeds", "1-2", "--test-seeds", "3,4,5", "--duration", "40"]


def run(args, tmp_path, name="out.json"):
    out = tmp_path / name
    p = subprocess.run([sys.executable, str(SCRIPT), *args, "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    return p, out


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("tune")
    p, out = run(TINY, tmp)
    assert p.returncode == 0, p.stderr
    return p.stdout, out.read_text()


def test_table_and_json(tiny):
    stdout, text = tiny
    doc = json.loads(text)
    assert doc["evaluations"] == 8 and doc["train_seeds"] == [1, 2]
    assert doc["test_seeds"] == [3, 4, 5] and doc["duration_s"] == 40
    keys = [p["key"] for p in doc["parameters"]]
    assert keys[:2] == ["tanh.caudal_max_hz", "tanh.scale_m"]
    for p in doc["parameters"]:
        assert p["low"] <= p["tuned"] <= p["high"]
        assert re.search(rf"^{re.escape(p['key'])}\s+\S+\s+\S+$", stdout, re.M)
    assert doc["overrides"] == [f"followers.0.controller.{p['key']}={p['tuned']!r}"
                                for p in doc["parameters"]]
    # The best candidate scored on the training seeds is the one reported.
    assert doc["train"]["tuned_objective_m"] == min(h["best_m"] for h in doc["history"])
    for which in ("default", "tuned"):
        s, trials = doc["test"][which], doc["test"][f"{which}_trials"]
        assert s["trials"] == 3 and [t["seed"] for t in trials] == [3, 4, 5]
        assert s["converged"] == sum(t["converged"] for t in trials)
        assert s["objective_m"] == pytest.approx(sum(t["objective_m"] for t in trials) / 3)
    d, t = doc["test"]["default"], doc["test"]["tuned"]
    assert "held-out seeds 3-5 (3 trials" in stdout
    assert re.search(rf"^distance sd \(mm\)\s+{d['dist_sd_m'] * 1e3:.2f}\s+"
                     rf"{t['dist_sd_m'] * 1e3:.2f}$", stdout, re.M)
    assert re.search(rf"^converged\s+{d['converged']}/3\s+{t['converged']}/3$", stdout, re.M)
    assert re.search(r"^tune_tanh: [0-9.]+ s \(", stdout, re.M)


def test_same_seed_same_json(tiny, tmp_path):
    _, text = tiny
    p, out = run(TINY, tmp_path)
    assert p.returncode == 0, p.stderr
    assert out.read_text() == text
    p, out = run(TINY + ["-j", "2"], tmp_path, "pool.json")  # a pool changes nothing
    assert p.returncode == 0, p.stderr
    assert out.read_text() == text
    p, out = run(TINY + ["--seed", "2"], tmp_path, "other.json")
    assert p.returncode == 0, p.stderr
    assert json.loads(out.read_text())["history"] != json.loads(text)["history"]


@pytest.fixture(scope="module")
def tune():
    """The example as a module (its main() is not run on import)."""
    spec = importlib.util.spec_from_file_location("tune_tanh", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_defaults_are_the_shipped_parameters(tune):
    for setup in tune.TANH_SETUPS:
        scenario, _ = tune.scenario_of(setup)
        sets = tune.overrides("followers.0.controller.", [p["default"] for p in tune.PARAMS])
        shipped = sim.Sim(scenario, seed=3, perception="analytic").run(60)["final_hash"]
        explicit = sim.Sim(scenario, seed=3, perception="analytic", set=sets).run(60)
        assert explicit["final_hash"] == shipped, setup


@pytest.mark.parametrize("flags, message", [
    (["--budget", "1"], "--budget: 1 is below 2"),
    (["--budget", "many"], "--budget: 'many' is not an integer"),
    (["--seed", "0"], "--seed: 0 is below 1"),
    (["--train-seeds", "1-3", "--test-seeds", "3-5"], "share 3"),
    (["--train-seeds", "5-2"], "--train-seeds"),
    (["--test-seeds", "a,b"], "seeds are N, N-M or a comma list"),
    (["--setup", "4.1_side_by_side"], "invalid choice"),
    (["--duration", "-5"], "must be a positive number"),
    (["--slot-tol", "-0.1"], "must be a non-negative distance"),
    (["-j", "0"], "--jobs: 0 is below 1"),
    (["--out", "/nonexistent/dir/x.json"], "no directory /nonexistent/dir"),
])
def test_bad_flags(tune, capsys, flags, message):
    with pytest.raises(SystemExit) as raised:
        tune.parse_args(flags)
    assert raised.value.code == 2 and message in capsys.readouterr().err


def test_bad_flag_exits_before_running():
    p = subprocess.run([sys.executable, str(SCRIPT), "--train-seeds", "0-9"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "held-out seeds must be disjoint" in p.stderr, p.stderr
    assert p.stdout == ""
