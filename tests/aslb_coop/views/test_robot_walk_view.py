"""The page of a robot's closed-loop walk (``robot-walk/1``, from ``aslb-coop walk --robot
bolt``): meshes in the agents' colours, force arrows at the feet along the world forces,
footholds; ``aslb-coop view walk.npz`` reads it; it renders in headless Chromium."""

from __future__ import annotations

import contextlib
import io
import re

import numpy as np
import pytest

from coop_common.meshcat.robot_layer import PALETTE
from tests._viz_data import animation_tracks, page_commands


@pytest.fixture(scope="module")
def bolt_walk(tmp_path_factory):
    """A real 4-step Bolt walk in MuJoCo: (walk.npz, its page)."""
    from aslb_coop.__main__ import main

    tmp = tmp_path_factory.mktemp("bolt_walk")
    with contextlib.redirect_stdout(io.StringIO()):
        rc = main(["walk", "--robot", "bolt", "--simulate", "--engine", "mujoco", "--steps",
                   "4", "--no-plots", "--out", str(tmp / "w"), "--html", str(tmp / "w.html")])
    assert rc == 0
    return tmp / "w" / "walk.npz", tmp / "w.html"


def test_meshes_in_agent_colours_and_legend(bolt_walk):
    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_robot
    from aslb_coop.views.agents_view import joint_owner
    from coop_common.meshcat.robot_layer import visual_geometry

    npz, page = bolt_walk
    html = page.read_text()
    loaded = load_robot("bolt", fixed_base=False)
    model = loaded.model
    owner = joint_owner(model, split_model(model, ["FL_HAA", "FR_HAA"]))
    geom, source = visual_geometry(model, loaded.path)
    assert source == "urdf" and "geometry: URDF meshes" in html
    colour_of = {c["path"].rsplit("/", 1)[-1]: c["object"]["materials"][0]["color"]
                 for c in page_commands(html)
                 if c["type"] == "set_object" and "/robot/visuals/" in c["path"]}
    assert set(colour_of) == {o.name for o in geom.geometryObjects}
    for o in geom.geometryObjects:
        assert colour_of[o.name] == PALETTE[owner[o.parentJoint]], o.name
    legend = re.search(r'<div id="legend">(.*?)</div>', html, re.S).group(1)
    for text in ("base_link (body)", "FR_SHOULDER (right leg)", "FL_SHOULDER (left leg)",
                 "contact forces", "foothold targets", "footholds made"):
        assert text in legend, text


def test_force_arrows_at_the_feet_along_world_forces(bolt_walk):
    import pinocchio as pin

    from aslb_coop.views.robot_walk_view import load_robot_walk
    from coop_common.meshcat.npz_input import frame_indices

    npz, page = bolt_walk
    z = load_robot_walk(npz)
    cmds = page_commands(page.read_text())
    tracks = animation_tracks(cmds)
    idx, _ = frame_indices(z["sim_t"], 30)
    shown = 0
    for i in range(0, len(idx), 7):
        k = idx[i]
        for j, leg in enumerate(("right", "left")):
            arrow = tracks[f"/meshcat/force/{leg}"]
            length = arrow[".scale"][i][1][1]
            f = z["sim_force"][k, j]
            if not (z["sim_contact"][k, j] and np.any(f)):
                assert length < 1e-3
                continue
            shown += 1
            assert np.allclose(arrow[".position"][i][1], z["sim_feet"][k, j], atol=1e-6)
            q = arrow[".quaternion"][i][1]
            y_axis = pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix()[:, 1]
            assert np.allclose(y_axis, f / np.linalg.norm(f), atol=1e-6)
    assert shown > 10
    made = [c for c in cmds if c["type"] == "set_object"
            and c["path"].startswith("/meshcat/footholds/")]
    assert len(made) >= 4  # one per touchdown (the first steps, and any double landing)


def test_view_cli_reads_a_robot_walk(bolt_walk, tmp_path, capsys):
    from aslb_coop.__main__ import main

    npz, _ = bolt_walk
    out = tmp_path / "v.html"
    assert main(["view", str(npz), "--html", str(out)]) == 0
    assert "bolt walk (closed loop)" in out.read_text()
    capsys.readouterr()


@pytest.mark.browser
@pytest.mark.slow
def test_bolt_walk_page_renders(bolt_walk, tmp_path):
    from matplotlib.colors import rgb_to_hsv
    from PIL import Image

    from coop_common.meshcat.browser import BrowserSession, find_chromium
    from tests.coop_common.meshcat.test_browser import colour_pixels

    browser = find_chromium()
    if browser is None:
        pytest.skip("no Chromium/Chrome executable on PATH (apt-get install chromium)")
    _, page = bolt_walk
    with BrowserSession(browser) as session:
        early, late = (rgb_to_hsv(np.asarray(Image.open(p).convert("RGB"), float) / 255.0)
                       for p in session.shots(page, [1200, 2300], tmp_path))
    mask = np.ones(early.shape[:2], bool)
    mask[:270, :290] = False                     # the legend
    mask[:24, -260:] = False                     # meshcat's controls
    for c in PALETTE[:3]:  # body, left leg, right leg
        assert colour_pixels(early, c, mask) >= 25, f"#{c:06x}"
    assert (np.abs(early[..., 2] - late[..., 2]) > 0.08)[mask].sum() > 300  # it moves
