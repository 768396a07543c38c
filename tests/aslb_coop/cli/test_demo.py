"""``aslb-coop demo``: one results folder with summary.json, index.html, pages and plots; every
link resolves; failures are recorded (not lost); bad input writes nothing."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from tests.conftest import assert_one_line_error

pytestmark = pytest.mark.slow  # end-to-end CLI runs

STEPS = ["certificate", "agents_page", "walk", "dock_proximity", "dock_long_range"]


@pytest.fixture(scope="module")
def fast_demo(tmp_path_factory):
    """The whole ``aslb-coop demo --quick`` through the real CLI (a subprocess, ~10 s)."""
    import subprocess
    import sys

    root = tmp_path_factory.mktemp("demo")
    out = root / "results"
    proc = subprocess.run([sys.executable, "-m", "aslb_coop", "demo", "--quick", "--out",
                           str(out)], capture_output=True, text=True, timeout=600)
    return root, out, proc


def test_fast_demo_results_folder(fast_demo):
    root, out, proc = fast_demo
    summary = json.loads((out / "summary.json").read_text())
    assert summary["format"] == "aslb-coop-demo/1" and list(summary["steps"]) == STEPS
    assert proc.returncode == (0 if summary["ok"] else 1), proc.stderr
    failed = [k for k, v in summary["steps"].items() if not v["ok"]]
    assert summary["ok"] == (not failed)
    assert len([ln for ln in proc.stderr.splitlines() if "demo: step" in ln]) == len(failed)
    for k in ("certificate", "agents_page", "dock_proximity", "dock_long_range"):
        assert summary["steps"][k]["ok"], (k, summary["steps"][k]["error"])
    walk = summary["steps"]["walk"]
    if "walk/walk.npz" in walk["files"]:  # even a walk stopped early gets its replay page
        assert "walk.html" in walk["files"] and (out / "walk.html").is_file()
    # the walk is simulated in closed loop, and the summary says how fast and whether it fell
    assert "--simulate --control wbc" in walk["command"]
    r = walk["result"]
    assert summary["walk"].startswith("simulated v = (") and "u_ref = (0.100, 0.000, 0.000)" \
        in summary["walk"]
    assert ("no fall" in summary["walk"]) == (r["fell"] is False)
    assert f"{r['simulated_mean_velocity_world'][0]:.3f}" in summary["walk"]
    long = summary["steps"]["dock_long_range"]["result"]
    assert long["docked"] is True and long["switch_time_s"] is not None  # NMPC -> LMPC
    cert = summary["steps"]["certificate"]["result"]
    assert cert["passed"] is True and cert["max_accel_error"] <= 1e-8
    assert [a["nv"] for a in cert["agents"]] == [6, 9, 9]  # paper Sec. 4.3: R6, R9, R9
    dock = summary["steps"]["dock_proximity"]
    assert dock["result"]["docked"] is True
    assert "dock_proximity.html" in dock["files"] and "dock_proximity/dock.npz" in dock["files"]
    assert summary["steps"]["agents_page"]["files"] == ["aslb_agents.html"]
    assert "--samples 5" in summary["steps"]["certificate"]["command"]  # quick
    # a short report: a header, one line per step, where to look; every listed file exists
    lines = proc.stdout.splitlines()
    assert len(lines) <= 15 and lines[-1] == f"open {out / 'index.html'}"
    assert len([ln for ln in lines if ln.startswith("[")]) == len(summary["steps"])
    assert all((out / f).is_file() for s in summary["steps"].values() for f in s["files"])
    assert not list(root.glob(".results.*"))  # the atomic temp folder is gone
    # commands in the summary name the final folder, not the temp one
    assert str(out) in dock["command"] and ".results." not in json.dumps(summary)


def test_index_links_resolve(fast_demo):
    _, out, _ = fast_demo
    page = (out / "index.html").read_text()
    links = re.findall(r'(?:href|src)="([^"]+)"', page)
    assert "summary.json" in links and "aslb_agents.html" in links
    assert any(lnk.endswith(".png") for lnk in links)
    for lnk in links:
        assert (out / lnk).is_file(), lnk


def test_failed_step_is_recorded_not_lost(tmp_path):
    from aslb_coop.cli.demo_report import index_html
    from aslb_coop.cli.demo_steps import run_step
    from coop_common.cli import parse_json

    bad = run_step("certificate", "aslb-coop", ["check", "no_such_robot", "--json"], tmp_path,
                   Path("results"))
    assert bad.returncode == 2 and not bad.ok and "no_such_robot" in bad.error
    assert "\n" not in bad.error and bad.result is None
    usage = run_step("x", "uav-ugv", ["dock", "--no-such-flag"], tmp_path, Path("results"))
    assert usage.returncode == 2 and "unrecognized" in usage.error
    assert "FAILED (exit 2)" in index_html([bad, usage], quick=True, seconds=1.0)
    assert parse_json('noise {"a": {"b": 1}} tail') == {"a": {"b": 1}}
    assert parse_json("{not json") is None


def test_demo_bad_step_writes_nothing(tmp_path, aslb_cli):
    out = tmp_path / "results"
    res = aslb_cli("demo", "--out", out, "--only", "certifcate")
    assert_one_line_error(res, 2, contains="certificate")
    assert not out.exists() and not list(tmp_path.iterdir())
