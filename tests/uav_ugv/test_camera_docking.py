"""Docking with the camera, the ground effect and the cooperating rover in the real sim."""

from __future__ import annotations

import math

import pytest

from uav_ugv.faults import FaultConfig
from uav_ugv.scenarios import make_scenario
from uav_ugv.sim import SimConfig, simulate
from uav_ugv.vision import CameraConfig


def _proximity(cfg: SimConfig, noise: float):
    sc = make_scenario("proximity", None, None, None, None, None)
    return simulate(sc, cfg, FaultConfig(noise_sigma=noise)).summary()


@pytest.mark.slow
def test_camera_docks_at_5cm_noise_and_the_rest_check_uses_its_fixes():
    s = _proximity(SimConfig(camera=CameraConfig()), 0.05)
    assert s["docked"] and s["outcome"] == "docked"
    kept = s["rest_checks"][-1]
    # camera fixes: a 0.1 mm std of the mean after the first 5 fixes (broadcast: 7 mm after 25)
    assert kept["verdict"] == "keep" and kept["fixes"] == 5 and kept["offset_std_m"] < 1e-4
    err = math.hypot(*s["final_position_error"][:2])
    assert err <= 0.01 and abs(kept["offset_m"] - err) < 2e-3  # it sees the true offset
    assert s["touchdown"]["vertical_speed_mps"] <= 0.3


@pytest.mark.slow
def test_ground_effect_and_cooperating_rover_dock_nominally():
    s = _proximity(SimConfig(ground_effect=True, cooperative_rover=True), 0.0)
    assert s["docked"] and not s["crashed"] and s["penetration_max_m"] < 0.005
    assert s["touchdown"]["vertical_speed_mps"] <= 0.3
