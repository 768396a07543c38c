"""``--out`` folders across commands, robot names vs folders, self-contained agent URDFs."""

from __future__ import annotations

import json
import shutil
import stat

import numpy as np
import pytest

from tests.conftest import assert_one_line_error


def _files(root):
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())


def test_walk_out_again_replaces_the_old_plots(aslb_cli, tmp_path):
    out = tmp_path / "w"
    assert aslb_cli("walk", "--steps", "1", "--out", out).returncode == 0
    pngs = [f for f in _files(out) if f.endswith(".png")]
    assert pngs
    (out / "my_notes.txt").write_text("keep me")
    res = aslb_cli("walk", "--steps", "1", "--no-plots", "--out", out)
    assert res.returncode == 0, res.stderr
    assert _files(out) == sorted([".coop-output.json", "my_notes.txt", "walk.npz"])
    assert (out / "my_notes.txt").read_text() == "keep me"
    assert stat.S_IMODE((out / "walk.npz").stat().st_mode) & 0o044  # not 0600


@pytest.mark.parametrize("cli,args", [
    ("aslb", ["walk", "--steps", "1"]),
    ("aslb", ["split", "bolt"]),
    ("uav", ["dock", "--scenario", "proximity", "--duration", "0.1"]),
])
def test_foreign_non_empty_out_is_refused(aslb_cli, uav_cli, tmp_path, cli, args):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "data.csv").write_text("1,2")
    run = uav_cli if cli == "uav" else aslb_cli
    res = run(*args, "--out", out)
    assert_one_line_error(res, 2, "--force")
    assert _files(out) == ["data.csv"]
    res = run(*args, "--out", out, "--force")
    assert res.returncode in (0, 1), res.stderr
    assert (out / "data.csv").read_text() == "1,2" and len(_files(out)) > 2


def test_a_folder_does_not_shadow_a_robot_name(aslb_cli, tmp_path):
    assert aslb_cli("split", "bolt", "--out", tmp_path / "bolt").returncode == 0
    import os
    import subprocess
    import sys

    from tests.conftest import REPO

    env = {**os.environ, "PYTHONPATH": str(REPO)}
    res = subprocess.run([sys.executable, "-m", "aslb_coop", "check", "bolt", "--samples", "2",
                          "--json"], cwd=tmp_path, capture_output=True, text=True, env=env,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    res = aslb_cli("check", tmp_path / "bolt")
    assert_one_line_error(res, 2, "is a folder, not a URDF")


@pytest.mark.slow  # split + page through the CLI
def test_view_shows_a_split_folder(aslb_cli, tmp_path):
    """Every agent URDF of the folder is drawn, each root where graph.json puts it."""
    import pinocchio as pin

    from aslb_coop.robots.loading import load_robot
    from aslb_coop.views.split_view import build_split_view

    out = tmp_path / "s"
    assert aslb_cli("split", "solo12", "--out", out).returncode == 0
    view = build_split_view(out)
    graph = json.loads((out / "graph.json").read_text())
    assert view.agents == [a["name"] for a in graph["agents"]]
    lumped = load_robot("solo12").model
    data = lumped.createData()
    pin.forwardKinematics(lumped, data, pin.neutral(lumped))
    for a, T in zip(graph["agents"][1:], view.root_placements[1:], strict=True):
        cut = next(c for c in graph["cuts"] if c["child_agent"] == graph["agents"].index(a))
        ref = data.oMi[lumped.getJointId(cut["joint"])].homogeneous
        np.testing.assert_allclose(T, ref, atol=1e-9)
    page = tmp_path / "p.html"
    res = aslb_cli("view", out, "--html", page)
    assert res.returncode == 0, res.stderr
    assert "agent 0: " in page.read_text()


def test_split_copy_meshes_compile_in_mujoco(aslb_cli, tmp_path):
    """A talos split with copied meshes still compiles in MuJoCo after the folder is moved,
    with every mesh loaded and the joints Pinocchio reads (MuJoCo fixes a URDF's root link to
    the world, so the free-flyer root is not among them)."""
    mujoco = pytest.importorskip("mujoco")
    from aslb_coop.core.export import load_agent_model

    res = aslb_cli("split", "talos", "--mesh-uris", "copy", "--out", tmp_path / "t")
    assert res.returncode == 0, res.stderr
    moved = tmp_path / "elsewhere"
    shutil.move(tmp_path / "t", moved)
    graph = json.loads((moved / "graph.json").read_text())
    for a in graph["agents"]:
        text = (moved / a["urdf"]).read_text()
        assert "package://" not in text and str(tmp_path) not in text
        m = mujoco.MjModel.from_xml_path(str(moved / a["urdf"]))
        pm = load_agent_model(moved / a["urdf"], a["root"] == "free_flyer")
        first = 2 if a["root"] == "free_flyer" else 1
        assert m.njnt == pm.njoints - first
        names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
        assert sorted(names) == sorted(pm.names[first:]), a["name"]
        assert 0 < m.nmesh <= text.count("<collision")  # collision meshes (visuals dropped)


def test_view_of_a_folder_without_graph_is_one_line(aslb_cli, tmp_path):
    (tmp_path / "plain").mkdir()
    res = aslb_cli("view", tmp_path / "plain", "--html", tmp_path / "p.html")
    assert_one_line_error(res, 2, "without graph.json")
    assert not (tmp_path / "p.html").exists()


def test_split_absolute_mesh_uris_are_files(aslb_cli, tmp_path):
    import re
    from pathlib import Path

    res = aslb_cli("split", "talos", "--mesh-uris", "absolute", "--out", tmp_path / "t")
    assert res.returncode == 0, res.stderr
    uris = re.findall(r'filename="([^"]+)"', (tmp_path / "t" / "torso_1_link.urdf").read_text())
    assert uris and all(u.startswith("/") and Path(u).is_file() for u in uris)


def test_default_outputs_go_under_results_which_git_ignores(tmp_path):
    import os
    import subprocess
    import sys

    from tests.conftest import REPO

    env = {**os.environ, "PYTHONPATH": str(REPO)}
    res = subprocess.run([sys.executable, "-m", "aslb_coop", "walk", "--steps", "1",
                          "--no-plots"], cwd=tmp_path, capture_output=True, text=True, env=env,
                         timeout=300)
    assert res.returncode == 0, res.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["results"]
    assert (tmp_path / "results" / "walk" / "walk.npz").is_file()
    assert "/results/" in (REPO / ".gitignore").read_text().split()
