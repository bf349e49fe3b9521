"""The compiled kernels' cache: one directory per version of the compiled sources, shared by
every way of running the package (numba checks only a cached function's own file, so a kernel
inlined from another file must change the directory), and the precompilation that fills it:
after it, ordinary use compiles nothing."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from rotor_bearing_sim import numba_cache


def _copy_model(tmp_path: Path) -> Path:
    model = tmp_path / "model"
    shutil.copytree(numba_cache.MODEL_DIR, model, ignore=shutil.ignore_patterns("__pycache__"))
    return model


def test_the_key_changes_with_a_compiled_module_and_only_then(tmp_path):
    model = _copy_model(tmp_path)
    key = numba_cache.source_key(model)
    with open(model / "modal.py", "a") as f:  # plain Python: its cache entries do not exist
        f.write("\n# an edit\n")
    assert numba_cache.source_key(model) == key
    for name in ("kernel.py", "dynamics.py", "faults.py", "array_views.py", "kernel_options.py"):
        text = (model / name).read_text()
        (model / name).write_text(text + "\n# an edit\n")
        assert numba_cache.source_key(model) != key, name
        (model / name).write_text(text)
    assert numba_cache.source_key(model) == key
    (model / "new_kernels.py").write_text("from numba import njit\n\n\n@njit(cache=True)\n"
                                          "def f(x):\n    return x\n")
    assert numba_cache.source_key(model) != key
    key = numba_cache.source_key(model)
    (model / "wrapped.py").write_text("import numba\n\n\ndef g(x):\n    return x\n\n\n"
                                      "f = numba.njit(g)\n")
    assert numba_cache.source_key(model) != key


def test_a_user_setting_is_kept_else_the_user_cache_directory(tmp_path):
    env = {"NUMBA_CACHE_DIR": str(tmp_path / "mine"), "XDG_CACHE_HOME": str(tmp_path)}
    assert numba_cache.configure(env) == str(tmp_path / "mine")
    assert env["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
    env = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    expected = tmp_path / "cache" / "rotor_bearing_sim" / "numba" / numba_cache.source_key()
    assert numba_cache.configure(env) == str(expected) == env["NUMBA_CACHE_DIR"]
    assert expected.is_dir()
    (tmp_path / "file").write_text("")  # a cache home that cannot hold directories
    env = {"XDG_CACHE_HOME": str(tmp_path / "file")}
    assert numba_cache.configure(env) is None and "NUMBA_CACHE_DIR" not in env


_NUMBA_SEES = """
import sys
if sys.argv[1] == "numba first":
    import numba  # noqa: F401
import rotor_bearing_sim.model.kernel  # noqa: F401
from numba.core import config
print(config.CACHE_DIR)
"""


def test_numba_uses_the_directory_whatever_was_imported_first(tmp_path):
    """A process that does not set NUMBA_CACHE_DIR (a console script, ``ros2 run``, a
    notebook) caches in the user cache directory, even if it imported numba before."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    expected = tmp_path / "rotor_bearing_sim" / "numba" / numba_cache.source_key()
    for order in ("model first", "numba first"):
        out = subprocess.run([sys.executable, "-c", _NUMBA_SEES, order], env=env,
                             capture_output=True, text=True, timeout=120)
        assert out.returncode == 0, out.stderr
        assert out.stdout.strip() == str(expected), order


_ORDINARY_USE = """
import json, sys
import numpy as np
import numba
from rotor_bearing_sim.config import load_config
from rotor_bearing_sim.model import modal_analysis, precompile, quasi_linear_equilibrium
from rotor_bearing_sim.model.dynamics import Simulator


def signatures():
    return {f"{m.__name__}.{name}": {str(s) for s in f.signatures}
            for m in list(sys.modules.values())
            if getattr(m, "__name__", "").startswith("rotor_bearing_sim.model")
            for name, f in vars(m).items() if isinstance(f, numba.core.registry.CPUDispatcher)}


precompile.precompile(lambda line: None)
before = signatures()
F = "bearings.left.faults."
for overrides in ([], ["model.contact_model:=quasi_linear"], ["model.cage_rotation:=false"],
                  ["model.contact_model:=quasi_linear", "model.coupling:=diagonal"],
                  [F + "inner_race.depth:=1e-5"],
                  [F + "outer_race.depth:=2e-5", F + "outer_race.growth_rate:=1e-4"],
                  [F + "ball.depth:=1e-5"], [F + "ball_diameter_std:=1e-6"],
                  [F + "cage_slip:=0.02", "bearings.right.faults.cage_slip:=0.01"],
                  ["model.contact_model:=quasi_linear", F + "outer_race.depth:=2e-5",
                   F + "cage_slip:=0.01"]):
    cfg = load_config(None, overrides)
    for sensors in (None, ()):
        sim = Simulator(cfg, accelerometers=sensors)
        sim.run(3)
        sim.run(5, matrices_every=2)
        sim.matrices()
        sim.derivative(0.0, np.zeros(10))
        sim.energy()
        sim.set_faults(load_config(None, [F + "outer_race.depth:=1e-5"]))
        sim.run(3)
    modal_analysis(sim.rotor, 3000.0)
    sim.rotor.bearings[0].ball_states(np.zeros(5))
quasi_linear_equilibrium(Simulator(load_config()).rotor)
after = signatures()
print(json.dumps({k: sorted(s - before.get(k, set())) for k, s in after.items()
                  if s - before.get(k, set())}))
"""


def test_after_precompiling_ordinary_use_compiles_nothing():
    """Every kernel the package runs, for the argument types it runs them with, is among those
    ``python -m rotor_bearing_sim.model.precompile`` compiles (and so caches at set-up)."""
    out = subprocess.run([sys.executable, "-c", _ORDINARY_USE], capture_output=True, text=True,
                         timeout=900)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout) == {}


def test_a_bad_configuration_for_the_child_compile_is_one_line_and_exit_2():
    for text, words in (("a: [1", "not valid YAML"),
                        ("spindle_sim: {ros__parameters: {speed_rpm: -5.0}}", "speed_rpm")):
        out = subprocess.run([sys.executable, "-m", "rotor_bearing_sim.model.precompile",
                              "--stepping-loops"], input=text, capture_output=True, text=True,
                             timeout=120)
        assert out.returncode == 2 and words in out.stderr
        assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
