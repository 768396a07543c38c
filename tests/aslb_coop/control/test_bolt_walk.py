"""Bolt (example-robot-data, ODRI point feet) walks on the generic cooperative controller in
both engines: short walks that check what the 20-step targets of benchmarks/walk_targets.py
measure at length (commanded speed, turning, torque limit, slip, QP health)."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.control import ClosedLoopConfig, walk_closed_loop
from aslb_coop.control.split_walk_robot import SplitWalkRobot, biped_gait
from aslb_coop.engines import make_engine
from aslb_coop.errors import InputError
from aslb_coop.wbc.profile import ODRI_PEAK_TORQUE


def _walk(engine: str, vx=0.1, vy=0.0, yaw_rate=0.0, steps=8):
    robot = SplitWalkRobot("bolt")
    gait = biped_gait(robot, u_ref=(vx, 0.0, -vy), yaw_rate=yaw_rate)
    return walk_closed_loop(ClosedLoopConfig(steps=steps, gait=gait),
                            make_engine(engine, robot="bolt"), robot)


@pytest.mark.parametrize("engine", ["pinocchio", "mujoco"])
@pytest.mark.slow
def test_bolt_walks_forward_at_the_commanded_speed(engine):
    res = _walk(engine)
    m = res.metrics()
    assert not res.fell and res.steps_completed == 8
    v = np.asarray(m["simulated_mean_velocity_heading"])
    assert np.linalg.norm(v - [0.1, 0.0]) <= 0.1 * 0.1 + 0.01
    assert m["max_torque_nm"] <= ODRI_PEAK_TORQUE + 1e-6
    assert m["torque_limit_nm"] == [ODRI_PEAK_TORQUE] * 6
    assert m["qp_failures"] == 0 and m["min_foot_separation_m"] > 0.02
    if engine == "pinocchio":
        assert m["max_foot_slip_m"] <= 0.002


@pytest.mark.slow
@pytest.mark.parametrize("engine", ["pinocchio", "mujoco"])
def test_bolt_turns_both_ways(engine):
    """A point-foot biped without a hip yaw joint turns through its double supports: the
    mean yaw rate follows the command's sign and size."""
    for w in (0.4, -0.4):
        m = _walk(engine, vx=0.0, yaw_rate=w, steps=20).metrics()
        assert not m["fell"]
        assert abs(m["simulated_mean_yaw_rate"] - w) <= 0.1 * abs(w) + 0.02


def test_walking_needs_a_biped():
    with pytest.raises(InputError, match="not a biped"):
        SplitWalkRobot("solo12")


@pytest.mark.slow
def test_bolt_walk_is_robust_to_the_qp_tolerance():
    """The same walk at ProxSuite eps_abs 1e-8 (default) and 1e-10: the same steps, speeds
    within 2 mm/s of each other."""
    from aslb_coop.wbc.qp import WbcSettings

    robot = SplitWalkRobot("bolt")
    gait = biped_gait(robot, u_ref=(0.2, 0.0, 0.0))
    out = []
    for eps in (1e-8, 1e-10):
        qp = WbcSettings(mu=0.7, tau_max=robot.torque_limit, eps=eps)
        res = walk_closed_loop(ClosedLoopConfig(steps=8, gait=gait, qp=qp),
                               make_engine("pinocchio", robot="bolt"), robot)
        assert not res.fell and res.qp_failures == 0
        out.append(np.asarray(res.simulated_mean_velocity_heading))
    assert np.abs(out[0] - out[1]).max() <= 0.002
