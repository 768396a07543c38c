"""Docking with the camera, the ground effect and the cooperating rover in the real sim."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from uav_ugv.estimation.vision import CameraConfig
from uav_ugv.sim import SimConfig, simulate
from uav_ugv.sweep.run import simulate_spec
from uav_ugv.sweep.space import DockSetup, FaultSpace, SamplingConfig, sample_specs
from uav_ugv.world.faults import FaultConfig
from uav_ugv.world.scenarios import make_scenario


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


@pytest.mark.slow
def test_marker_at_the_image_edge_on_the_approach_does_not_crash():
    """Seed 1, run 84 of the 5 cm + camera sweep: 1.1 m beside the pad and 0.9 m above it
    the marker's corners came and went at the image's edge; the aided state, dead-reckoned on
    the force estimate between them, drifted 25 cm high, the quad sank at 0.9 m/s, hit the
    platform's edge at 0.47 m/s and fell off (9.5 s).  Bounded by the broadcast estimate it
    descends and lands normally (first touchdown after 13 s)."""
    specs = sample_specs(85, 1, FaultSpace.parse({"noise": "0.05"}), SamplingConfig(),
                         DockSetup(camera=CameraConfig()))
    s = simulate_spec(replace(specs[84], duration_s=12.0)).summary()
    assert not s["crashed"] and s["penetration_max_m"] < 0.005
    assert all(td["vertical_speed_mps"] <= 0.3 for td in s["touchdowns"])
