"""index.html and the closing summary of ``aslb-coop demo``, from step results."""

from __future__ import annotations

import re

from aslb_coop.cli.demo_report import index_html, summary_lines
from aslb_coop.cli.demo_steps import StepResult


def _steps():
    cert = StepResult("certificate", "aslb-coop check aslb --json", 0, 0.2,
                      {"passed": True, "max_accel_error": 5.5e-12, "max_wrench_error": 3.2e-13,
                       "lumped_nv": 12, "agents": [{"name": "body", "nv": 6}]},
                      error="aslb-coop: warning: something logged")
    walk = StepResult("walk", "aslb-coop walk", 0, 1.0,
                      {"mean_body_velocity": [0.1012, 0.0, 0.03], "lateral_drift_m": 0.055,
                       "fell": False, "simulated_mean_body_velocity": [0.081, 0, 0]},
                      files=["walk/fig14_body_velocity.png", "walk/walk.npz", "walk.html",
                             "walk/fig10_step1_trajectories.png",
                             "walk/plan_vs_simulation.png"])
    prox = StepResult("dock_proximity", "uav-ugv dock", 0, 1.6,
                      {"docked": True, "dock_time_s": 3.52, "switch_time_s": None,
                       "final_position_error": [-0.0068, 0.0063, -0.006],
                       "nmpc_solve_ms": {"median": None, "count": 0}},
                      files=["dock_proximity/trajectory.png", "dock_proximity/states.png",
                             "dock_proximity.html"])
    return [cert, walk, prox]


def test_index_reads_as_prose_in_order():
    page = index_html(_steps(), quick=True, seconds=3.0)
    text = re.sub(r"<[^>]+>", " ", page)
    for key in ("max_accel_error", "lateral_drift_m", "final_position_error", "dock_time_s"):
        assert key not in text  # readable names, not raw keys
    assert "max acceleration error, agents vs lumped" in text and "[m/s², rad/s²]" in text
    assert "final position error x, y, z [mm]" in text and "[-6.8, 6.3, -6.0]" in text
    assert "never (LMPC only)" in text
    assert "something logged" not in page  # stderr of a successful step is not shown
    assert page.index("fig10_step1") < page.index("fig14_body") < page.index("plan_vs_sim")
    assert page.index("dock_proximity/states.png") < page.index("dock_proximity/trajectory.png")
    assert "No NMPC-time figure" in page and "3D replay of the proximity docking" in page
    assert "(paper Fig. 10)" in text


def test_summary_has_one_line_per_part():
    lines = summary_lines(_steps())
    assert len(lines) == 3
    assert lines[0].startswith("certificate: passed") and "5.5e-12" in lines[0]
    assert "0.101 m/s" in lines[1] and "no fall" in lines[1]
    assert "docked at 3.52 s" in lines[2] and "LMPC only" in lines[2] and "mm" in lines[2]
