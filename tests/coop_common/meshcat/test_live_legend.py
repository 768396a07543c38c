"""The live viewer shows the same legend as the static page."""

from __future__ import annotations

import re
import signal
import subprocess
import sys
import time
import urllib.request

import pytest


@pytest.mark.slow
def test_live_viewer_serves_the_static_pages_legend(tmp_path):
    from aslb_coop.views.agents_view import build_agents_view
    from coop_common.meshcat.page import legend_html

    view = build_agents_view("bolt")
    expected = legend_html(view.scene.legend, view.scene.notes)
    assert "agent 0: " in expected  # numbered as graph.json numbers them
    p = subprocess.Popen([sys.executable, "-m", "aslb_coop", "view", "bolt"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = p.stdout.readline()
        url = re.search(r"http://127\.0\.0\.1:\d+/viewer", line)
        assert url, line
        page = urllib.request.urlopen(url.group(0), timeout=10).read().decode()
        assert '<iframe src="static/"' in page and 'id="legend"' in page
        legend = ""
        for _ in range(50):
            legend = urllib.request.urlopen(url.group(0).replace("/viewer", "/legend"),
                                            timeout=10).read().decode()
            if legend:
                break
            time.sleep(0.1)
        assert legend.endswith(expected) and "bolt" in legend
        p.send_signal(signal.SIGINT)
        p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert p.returncode == 130
