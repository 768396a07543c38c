"""``walk --simulate --terrain``: the ground reaches the engine, the controller is not told."""

from __future__ import annotations

import json

import pytest


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["mujoco", "pinocchio"])
def test_bolt_walks_up_a_slope_it_is_not_told_of(aslb_cli, tmp_path, engine):
    res = aslb_cli("walk", "--robot", "bolt", "--simulate", "--engine", engine, "--steps", "6",
                   "--terrain", "slope:5", "--out", tmp_path / "w", "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    assert s["steps_completed"] == 6 and not s["fell"]
    assert s["simulated_mean_velocity_heading"][0] > 0.07 and s["terrain"] == "slope:5"


def test_a_terrain_flag_needs_the_closed_loop(aslb_cli, tmp_path):
    res = aslb_cli("walk", "--simulate", "--control", "ff", "--terrain", "slope:5", "--out",
                   tmp_path / "w")
    assert res.returncode == 2 and "--terrain" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "w").exists()
