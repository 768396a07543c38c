"""Every example in examples/ runs as a user runs it (a subprocess from the repository root,
small arguments) and prints a real check: the certificate passed, coupled == pinocchio.aba,
the walk made its steps, the quad docked, the sweep returned its rows; the notebook's code
cells run in order and give the inline meshcat view."""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import REPO

pytestmark = [pytest.mark.slow,
              pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated")]

EXAMPLES = REPO / "examples"


def run_example(name: str, *args: str | Path) -> str:
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *map(str, args)], cwd=REPO,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"{name} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return proc.stdout


def number(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    assert m, f"no match for {pattern!r} in:\n{text}"
    return float(m.group(1))


def test_split_and_certify_a_urdf_path():
    import aslb_coop

    urdf = aslb_coop.resolve_urdf("bolt")  # a path, as a user passes their own URDF
    out = run_example("split_and_certify.py", urdf, 5)
    assert f"{urdf}: lumped nq=13 nv=12, 3 agents, 2 cuts" in out
    assert "certificate: PASSED over 5 states" in out
    assert number(r"max \|a - aba\| = (\S+),", out) < 1e-8


def test_coupled_dynamics_matches_aba():
    out = run_example("coupled_dynamics.py", "solo12", 3)
    assert out.count("|a - aba| =") == 3
    assert number(r"max \|coupled - pinocchio.aba\| = (\S+) over 3 states", out) < 1e-8


def test_walk_bolt_mujoco_makes_its_steps(tmp_path):
    out = run_example("walk_bolt_mujoco.py", tmp_path, 4, 0.1)
    assert "bolt (mujoco): 4/4 steps, fell=False" in out
    z = np.load(tmp_path / "walk.npz")
    assert len(z["sim_touchdowns"]) >= 4  # the steps are in the written result too
    assert float(z["sim_q_tree"][-1, 0] - z["sim_q_tree"][0, 0]) > 0.02  # it moved forward [m]
    page = (tmp_path / "walk.html").read_text()
    assert "bolt walk" in page and len(page) > 100_000  # the meshes are in the page


def test_dock_custom_docks(tmp_path):
    import uav_ugv

    out = run_example("dock_custom.py", tmp_path, 3)
    assert "docked=True" in out
    d = uav_ugv.read_npz(tmp_path / "dock.npz")
    summary = d["summary"]
    assert summary["docked"] is True
    gap = np.linalg.norm(d["quad_state"][-1, :2] - d["dock_point"][-1, :2])
    assert gap < 0.05  # [m] the quad sits on the pad at the end
    assert "UAV-UGV docking" in (tmp_path / "dock.html").read_text()


def test_sweep_dask_returns_its_rows():
    out = run_example("sweep_dask.py", 2, 6)
    assert "Dask scheduler tcp://127.0.0.1:" in out
    assert len(re.findall(r"^  run \d: ", out, flags=re.M)) == 2
    assert re.search(r"docked [0-2]/2 in .* \(dask:tcp://127\.0\.0\.1:\d+\)", out)


def test_notebook_cells_run_and_show_the_split_robot(capsys):
    nb = json.loads((EXAMPLES / "split_robot.ipynb").read_text())
    ns: dict = {}
    last = None
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        tree = ast.parse("".join(cell["source"]))
        tail = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        exec(compile(tree, "<cell>", "exec"), ns)  # noqa: S102 - the notebook's own cells
        value = eval(compile(ast.Expression(tail.value), "<cell>", "eval"), ns) if tail else None
        last = value if value is not None else last
    assert ns["cert"].passed and ns["cert"].max_accel_error < 1e-8
    assert len(ns["view"].agents) == 5 and len(ns["view"].cuts) == 4  # solo12: body + 4 legs
    html = last._repr_html_()  # meshcat's render_static(): the scene inside the cell
    assert "<iframe srcdoc=" in html and len(html) > 100_000
    assert "agent FL_SHOULDER" in capsys.readouterr().out
