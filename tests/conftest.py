"""Shared fixtures: robot models, CLI runner, RNG."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

REPO = Path(__file__).resolve().parent.parent
URDF_DIR = REPO / "urdf"
DATA = REPO / "tests" / "data"


def load_script(name: str) -> ModuleType:
    """``scripts/<name>.py`` imported as the module ``name``."""
    spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@dataclass
class CliResult:
    """Outcome of one CLI call in a subprocess."""

    returncode: int
    stdout: str
    stderr: str


def _run(module: str, args: list[str], cwd: Path | None = None, timeout: float = 600) -> CliResult:
    proc = subprocess.run(
        [sys.executable, "-m", module, *args],
        capture_output=True, text=True, cwd=cwd, timeout=timeout,
    )
    return CliResult(proc.returncode, proc.stdout, proc.stderr)


@pytest.fixture
def aslb_cli():
    """Run ``aslb-coop ARGS`` in a subprocess (as a user would)."""
    return lambda *args, **kw: _run("aslb_coop", [str(a) for a in args], **kw)


@pytest.fixture
def uav_cli():
    """Run ``uav-ugv ARGS`` in a subprocess (as a user would)."""
    return lambda *args, **kw: _run("uav_ugv", [str(a) for a in args], **kw)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


def assert_one_line_error(res: CliResult, code: int = 2, contains: str | None = None) -> None:
    """The CLI failed with ``code``, printed one line on stderr, and no traceback."""
    assert res.returncode == code, (res.returncode, res.stdout, res.stderr)
    lines = [ln for ln in res.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, res.stderr
    assert "Traceback" not in res.stderr
    if contains is not None:
        assert contains.lower() in lines[0].lower(), lines[0]


@pytest.fixture(scope="session")
def sim():
    """The closed-loop ASLB simulation model (tree + loop closures + point feet)."""
    from aslb_coop.simulate import aslb_sim_model

    return aslb_sim_model()


def aslb_stance(x: float, z: float = 0.14, y: float = -0.344) -> np.ndarray:
    """Tree configuration of the ASLB standing with feet at (x, y, +-z) in F_B [m]."""
    from aslb_coop.robots.aslb import kinematics as K
    from aslb_coop.robots.aslb.params import nominal_base_placement

    thr = K.inverse_kinematics(np.array([x, y, z]), "right")
    thl = K.inverse_kinematics(np.array([x, y, -z]), "left")
    return K.tree_configuration(nominal_base_placement(-y), thr, thl)


@pytest.fixture(scope="session")
def balanced(sim):
    """Symmetric ASLB double stance, CoM above the foot line: (q, static torques, forces)."""
    import pinocchio as pin

    from aslb_coop.simulate.model import evaluate

    x = 0.0
    for _ in range(20):
        q = aslb_stance(x)
        com = pin.centerOfMass(sim.model, sim.data, q)
        x = com[0] - q[0]            # feet under the CoM (body x == world x here)
    q = aslb_stance(x)
    kin = evaluate(sim, q, np.zeros(sim.nv))
    S = np.zeros((sim.nv, 6))
    S[sim.act_v, range(6)] = 1.0
    A = np.hstack([S, kin.J_cl.T, kin.J_foot["right"].T, kin.J_foot["left"].T])
    sol = np.linalg.lstsq(A, kin.b, rcond=None)[0]
    assert np.abs(A @ sol - kin.b).max() < 1e-9   # static equilibrium exists
    return q, S @ sol[:6], np.r_[sol[-6:]]


def pytest_collection_modifyitems(config, items):
    """CLI runs are end-to-end runs: mark them ``slow`` (``pytest -m "not slow"`` skips them)."""
    for item in items:
        if {"aslb_cli", "uav_cli"} & set(getattr(item, "fixturenames", ())) \
                or "cli" in item.name.split("[")[0]:
            item.add_marker(pytest.mark.slow)
