"""The exported pages in a real browser: headless Chromium (software WebGL) renders them from
disk with no server; the agents' colours appear in the canvas and the animation advances
between two virtual times.  Skips only where no Chromium exists, and never in CI (CI=true).

One Chromium serves all pages over the DevTools pipe (:class:`BrowserSession`); one more test
drives ``scripts/render_page.sh`` (Chromium's own ``--screenshot`` flag)."""

from __future__ import annotations

import os
import subprocess

import numpy as np
import pytest

from coop_common.meshcat.browser import BrowserSession, find_chromium
from coop_common.meshcat.robot_layer import NODE_COLOUR, PALETTE
from tests._viz_data import synth_dock, synth_walk

pytestmark = [pytest.mark.browser, pytest.mark.slow,
              pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated")]

CHROMIUM = find_chromium()
IN_CI = os.environ.get("CI", "").strip().lower() in ("1", "true", "yes")
T_EARLY_MS, T_LATE_MS = 1200, 2600


from tests.conftest import REPO  # noqa: E402


def _need_chromium() -> str:
    if CHROMIUM is None:
        msg = "no Chromium/Chrome executable on PATH (apt-get install chromium, or set $CHROMIUM)"
        if IN_CI:
            pytest.fail(f"CI must run the browser test: {msg}")
        pytest.skip(msg)
    return CHROMIUM


@pytest.fixture(scope="module")
def browser():
    with BrowserSession(_need_chromium()) as session:
        yield session


def _hsv(png) -> np.ndarray:
    from matplotlib.colors import rgb_to_hsv
    from PIL import Image

    rgb = np.asarray(Image.open(png).convert("RGB"), float) / 255.0
    return rgb_to_hsv(rgb)


def _scene_mask(shape) -> np.ndarray:
    """Pixels of the 3D canvas: not the legend (top-left) nor meshcat's controls bar."""
    h, w = shape[:2]
    m = np.ones((h, w), bool)
    m[:270, :290] = False  # legend box (LEGEND_WIDTH_PX + padding, up to ~12 lines)
    m[:24, w - 260:] = False  # "Open Controls"
    return m


def colour_pixels(hsv: np.ndarray, colour: int, mask: np.ndarray) -> int:
    """Canvas pixels whose hue is within 12 deg of ``colour`` (saturated, not dark)."""
    from matplotlib.colors import rgb_to_hsv

    rgb = np.array([(colour >> 16) & 255, (colour >> 8) & 255, colour & 255]) / 255.0
    h0 = rgb_to_hsv(rgb)[0]
    dh = np.abs(hsv[..., 0] - h0)
    dh = np.minimum(dh, 1.0 - dh)
    hit = (dh < 12 / 360) & (hsv[..., 1] > 0.35) & (hsv[..., 2] > 0.2) & mask
    return int(hit.sum())


def _shots(page, tmp, browser, late_ms=T_LATE_MS):
    a, b = browser.shots(page, [T_EARLY_MS, late_ms], tmp)
    return _hsv(a), _hsv(b)


def _assert_rendered_and_moving(early, late, colours, min_px=25, min_saturated=0.002):
    mask = _scene_mask(early.shape)
    for c in colours:  # every expected colour in the canvas, at both instants
        for img in (early, late):
            n = colour_pixels(img, c, mask)
            assert n >= min_px, f"colour #{c:06x}: only {n} pixels in the canvas"
    sat = (early[..., 1] > 0.35) & mask
    assert sat.mean() > min_saturated, "canvas is blank (no saturated pixels)"
    changed = np.abs(early[..., 2] - late[..., 2]) > 0.08
    assert (changed & mask).sum() > 300, "the animation did not advance between the two shots"


def test_agents_page_renders_and_animates(tmp_path, browser):
    from aslb_coop.views.agents_view import build_agents_view

    view = build_agents_view("bolt")
    page = view.scene.save_html(tmp_path / "bolt_agents.html")
    early, late = _shots(page, tmp_path, browser)
    _assert_rendered_and_moving(early, late, view.colours)
    assert len(view.colours) == 3 and view.colours == PALETTE[:3]


def test_agents_page_primitives_nested_cut(tmp_path, browser):
    """A URDF whose meshes do not resolve: primitives from the model; 4 agents, 4 colours."""
    from aslb_coop.robots.catalog import resolve_urdf
    from aslb_coop.views.agents_view import build_agents_view

    text = resolve_urdf("solo12").read_text().replace("package://", "package://missing/")
    urdf = tmp_path / "solo12_nomesh.urdf"
    urdf.write_text(text)
    view = build_agents_view(str(urdf), cuts=["FL_HAA", "FL_KFE", "HR_HAA"])
    assert view.geometry == "primitives" and len(view.agents) == 4
    early, late = _shots(view.scene.save_html(tmp_path / "solo_prims.html"), tmp_path, browser)
    _assert_rendered_and_moving(early, late, view.colours, min_px=15)
    assert colour_pixels(early, NODE_COLOUR, _scene_mask(early.shape)) > 0  # nodes drawn on top


def test_walk_page_plan_and_sim(tmp_path, browser):
    from aslb_coop.views.walk_view import export_walk_html

    page = export_walk_html(synth_walk(tmp_path / "walk.npz", sim=True), tmp_path / "walk.html")
    early, late = _shots(page, tmp_path, browser)
    # the simulated robot is the main actor (its agents' colours); the synthetic forces are
    # too small for their arrows to fill 10 pixels
    _assert_rendered_and_moving(early, late, PALETTE[:3], min_px=10)


def test_dock_page(tmp_path, browser):
    from uav_ugv.views import LMPC_COLOUR, NMPC_COLOUR, ROVER_COLOUR, export_dock_html

    page = export_dock_html(synth_dock(tmp_path / "dock.npz"), tmp_path / "dock.html")
    early, late = _shots(page, tmp_path, browser)
    _assert_rendered_and_moving(early, late, [NMPC_COLOUR, LMPC_COLOUR, ROVER_COLOUR],
                                min_px=10)


def test_render_page_script(tmp_path):
    """scripts/render_page.sh: Chromium's --screenshot flag on a page opened from disk."""
    _need_chromium()
    from aslb_coop.views.agents_view import build_agents_view

    view = build_agents_view("aslb", duration_s=1.0)
    page = view.scene.save_html(tmp_path / "page.html")
    png = tmp_path / "shot.png"
    res = subprocess.run(["bash", str(REPO / "scripts/render_page.sh"), str(page), str(png),
                          "800"], capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr
    img = _hsv(png)
    for c in view.colours:
        assert colour_pixels(img, c, _scene_mask(img.shape)) >= 25


def test_real_docking_run_page(tmp_path, browser):
    """A real `uav-ugv dock --scenario proximity` run (LMPC throughout), replayed."""
    import contextlib
    import io

    from uav_ugv.__main__ import main as uav_main
    from uav_ugv.views import LMPC_COLOUR, QUAD_COLOUR, ROVER_COLOUR

    page = tmp_path / "prox.html"
    with contextlib.redirect_stdout(io.StringIO()):
        rc = uav_main(["dock", "--scenario", "proximity", "--out", str(tmp_path / "run"),
                       "--no-plots", "--html", str(page)])
    assert rc == 0 and page.is_file()
    early, late = _shots(page, tmp_path, browser)
    # the whole approach is framed, so the vehicles are small: the colour checks carry it
    _assert_rendered_and_moving(early, late, [QUAD_COLOUR, ROVER_COLOUR, LMPC_COLOUR],
                                min_px=10, min_saturated=0.001)


def test_real_walk_page(tmp_path, browser):
    """A real `aslb-coop walk --steps 2` (the walk saves what it has even if it stops)."""
    import contextlib
    import io

    from aslb_coop.__main__ import main as aslb_main
    from aslb_coop.views.walk_view import FORCE_COLOUR, export_walk_html

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        aslb_main(["walk", "--steps", "2", "--out", str(tmp_path / "run"), "--no-plots"])
    npz = tmp_path / "run" / "walk.npz"
    assert npz.is_file()
    page = export_walk_html(npz, tmp_path / "walk.html")
    t = np.load(npz)["t"]
    half = 500 * float(t[-1] - t[0])  # half the clip: the looped animation shows another phase
    early, late = _shots(page, tmp_path, browser, late_ms=T_EARLY_MS + max(half, 100))
    _assert_rendered_and_moving(early, late, PALETTE[:3] + [FORCE_COLOUR], min_px=10)
