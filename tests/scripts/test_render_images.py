"""scripts/render_images.py: the README pictures (no Chromium: one line, exit 2; a blank canvas
is refused; the full run renders the three PNGs, each showing coloured content)."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from coop_common.meshcat.browser import find_chromium
from tests.conftest import REPO, load_script

ri = load_script("render_images")


def test_no_chromium_is_one_line_and_exit_2(tmp_path):
    env = {**os.environ, "PATH": str(tmp_path), "CHROMIUM": ""}
    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "render_images.py"),
                           "--out", str(tmp_path / "img")], cwd=REPO, env=env,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.strip().count("\n") == 0 and "no Chromium" in proc.stderr
    assert not (tmp_path / "img").exists()  # nothing written


def test_a_blank_canvas_is_refused(tmp_path):
    from PIL import Image

    blank = tmp_path / "blank.png"
    rgb = np.full((600, 1000, 3), 230, np.uint8)
    rgb[:250, :250] = (255, 0, 0)  # colours in the legend corner only do not count
    Image.fromarray(rgb).save(blank)
    with pytest.raises(ri.Failed, match="blank"):
        ri.check_not_blank(blank)
    rgb[300:340, 480:540] = (40, 160, 40)  # a green robot in the canvas
    Image.fromarray(rgb).save(blank)
    ri.check_not_blank(blank)


@pytest.mark.slow
@pytest.mark.browser
@pytest.mark.skipif(find_chromium() is None, reason="no Chromium on PATH")
def test_renders_the_three_pictures(tmp_path):
    from PIL import Image

    proc = subprocess.run([sys.executable, str(REPO / "scripts" / "render_images.py"),
                           "--out", str(tmp_path)], cwd=REPO, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 3
    for name in ("walk_bolt.png", "dock_long_range.png", "dock_approach.png"):
        png = tmp_path / name
        assert Image.open(png).size == (1000, 600) and png.stat().st_size < 300_000
        ri.check_not_blank(png)
