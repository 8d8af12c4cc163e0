"""The package shoal as a user meets it: build/venv imports it without PYTHONPATH, every
subpackage imports, `import shoal` alone loads nothing heavy (Debian's python3 runs shoal.sweep
without the venv), and build/bin's entry points are the package's."""
import os
import pathlib
import subprocess
import sys

BIN = pathlib.Path(os.environ.get("SHOAL_BIN_DIR", "build/bin")).resolve()
BUILD = BIN.parent
VENV_PY = BUILD / "venv" / "bin" / "python3"
SUBPACKAGES = ["node", "protocol", "sweep", "view", "validation", "validation.formation", "log",
               "sim", "gym", "fit"]


def clean_env():
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return env


def test_venv_imports_every_part_without_pythonpath():
    code = "import shoal; " + "; ".join(f"import shoal.{p}" for p in SUBPACKAGES) + \
           "; print(shoal.__file__)"
    out = subprocess.run([str(VENV_PY), "-c", code], env=clean_env(), check=True,
                         capture_output=True, text=True).stdout
    assert pathlib.Path(out.strip()).resolve() == BUILD / "python" / "shoal" / "__init__.py"


def test_import_shoal_is_light():
    code = ("import sys; sys.path.insert(0, %r); import shoal, shoal.sweep; "
            "heavy = [m for m in ('lcm', 'rerun', 'gymnasium', 'pettingzoo', 'shoal.sim') "
            "if m in sys.modules]; print(heavy)" % str(BUILD / "python"))
    out = subprocess.run(["/usr/bin/python3", "-c", code], env=clean_env(), check=True,
                         capture_output=True, text=True).stdout
    assert out.strip() == "[]"
    from shoal import truth_t  # the message types, as lcm-gen's package gives them
    assert truth_t.__name__ == "truth_t"


def test_entry_points_are_the_package():
    for tool, module in (("shoal-sweep", "shoal.sweep"), ("shoal-view", "shoal.view"),
                         ("shoal-fit", "shoal.fit")):
        text = (BIN / tool).read_text()
        assert f"-m {module}" in text
        r = subprocess.run([str(BIN / tool), "--help"], env=clean_env(), capture_output=True,
                           text=True)
        assert r.returncode == 0 and "usage" in r.stdout.lower()


def test_gym_registered_on_import():
    code = "import gymnasium, shoal.gym; print('shoal/Follow-v0' in gymnasium.registry)"
    out = subprocess.run([str(VENV_PY), "-c", code], env=clean_env(), check=True,
                         capture_output=True, text=True).stdout
    assert out.strip() == "True"
