"""Ground effect (Cheeseman-Bennett) and the cooperating rover (priority tasks)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uav_ugv.control.cooperation import CooperativeRover, prioritized_rates
from uav_ugv.vehicles.contact import PlatformState
from uav_ugv.vehicles.models import rk4, rover_dynamics
from uav_ugv.vehicles.params import RoverParams
from uav_ugv.world.faults import FaultConfig
from uav_ugv.world.ground_effect import GroundEffect, cheeseman_bennett, thrust_gain
from uav_ugv.world.manoeuvre import RoverManoeuvre
from uav_ugv.world.terrain import parse_terrain


def test_cheeseman_bennett_formula_and_clamps():
    r = 0.127
    # T_IGE / T_OGE = 1 / (1 - (R / 4 z)^2): 16/15 at z = R, 64/63 at z = 2 R
    assert cheeseman_bennett(r, r) == pytest.approx(16 / 15, rel=1e-12)
    assert cheeseman_bennett(2 * r, r) == pytest.approx(64 / 63, rel=1e-12)
    # below R/2 the height is clamped: 1 / (1 - 1/4) = 4/3, finite at z -> 0 and below
    for z in (0.5 * r, 0.1 * r, 0.0, -0.01):
        assert cheeseman_bennett(z, r) == pytest.approx(4 / 3, rel=1e-12)
    assert cheeseman_bennett(25 * r, r) == 1.0
    z = np.linspace(0.5 * r, 20 * r, 50)
    assert np.all(np.diff(cheeseman_bennett(z, r)) < 0)  # decreasing with height


def test_thrust_gain_over_the_plate_and_over_the_ground():
    ge = GroundEffect()
    np.testing.assert_allclose(np.abs(ge.hubs[:, :2]), 0.159)  # urdf/quadcopter.urdf
    plat = PlatformState(np.array([0.0, 0.0, -0.1]), np.eye(3), np.zeros(3), np.zeros(3))
    flat = parse_terrain("flat")
    x_q = np.zeros(12)
    for h in (0.02, 0.1, 0.3):  # feet h above the plate top; the hubs 5 cm higher
        x_q[:3] = [0.0, 0.0, -0.1 - h]
        want = 1.0 / (1.0 - (0.127 / (4 * max(h + 0.05, 0.0635))) ** 2)
        assert thrust_gain(x_q, plat, (0.25, 0.20), flat, ge) == pytest.approx(want, rel=1e-12)
    x_q[:3] = [3.0, 0.0, -0.4]  # beside the rover: the ground, 0.45 m below the hubs
    want = 1.0 / (1.0 - (0.127 / (4 * 0.45)) ** 2)
    assert thrust_gain(x_q, plat, (0.25, 0.20), flat, ge) == pytest.approx(want, rel=1e-12)
    x_q[:3] = [3.0, 0.0, -4.0]
    assert thrust_gain(x_q, plat, (0.25, 0.20), flat, ge) == 1.0


def test_priority_ranks_the_cooperation_task():
    mission = np.array([0.5, 0.3])
    # mission first: it fills both rates, the heading task has no null space left
    np.testing.assert_allclose(prioritized_rates(mission, -0.2, False, 0.2), [0.5, 0.3])
    # heading first: wz' from the heading task, vx' from the mission in its null space, bounded
    np.testing.assert_allclose(prioritized_rates(mission, -0.2, True, 0.2), [0.2, -0.2])
    np.testing.assert_allclose(prioritized_rates(np.array([0.1, 0.3]), -0.2, True, 0.2),
                               [0.1, -0.2])


@pytest.mark.parametrize("near", [True, False])
def test_cooperating_rover_holds_its_heading_only_in_the_final_approach(near):
    rp = RoverParams.from_urdf()
    faults = FaultConfig()
    x_r = np.array([0.0, 0.0, 0.3, 0.8, 0.2])  # turning at 0.2 rad/s
    man = RoverManoeuvre(faults, np.random.default_rng(0), v0=0.8, yaw_rate0=0.2)
    coop = CooperativeRover(man, faults)
    dt = 0.02
    for k in range(250):  # 5 s
        t = k * dt
        pad = np.array([x_r[0], x_r[1], -0.1])
        x_q = np.zeros(12)
        x_q[:3] = pad + (np.array([0.3, 0.0, -0.5]) if near else np.array([8.0, 0.0, -3.0]))
        u = coop.traction(t, dt, x_r, x_q, pad, rp.mass, rp.j_z, rp.track_width)
        x_r = rk4(rover_dynamics, x_r, u, dt, rp)
    if near:
        assert coop.cooperating and abs(x_r[4]) < 0.01
        assert abs(x_r[2] - 0.3) < 0.05  # held near the heading of the approach's start
    else:
        assert not coop.cooperating and x_r[4] == pytest.approx(0.2, abs=1e-3)
        assert x_r[2] == pytest.approx(0.3 + 0.2 * 5.0, abs=0.02)
    assert x_r[3] == pytest.approx(0.8, abs=1e-3)  # the mission's speed is kept
    assert math.isfinite(coop.time_cooperating)
