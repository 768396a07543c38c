"""Balance under the cooperative whole-body QP (``aslb_coop.control.balance_loop``): Talos on
its soles and solo12 on its point feet in MuJoCo, Talos in the Pinocchio simulator (sole
corners), and the fall check. Short runs: each proves its property in a few seconds of sim."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.control.balance_loop import BalanceConfig, balance, fall_check, link_clearance
from aslb_coop.control.balance_robot import BalanceRobot
from aslb_coop.control.push import Push
from aslb_coop.engines import make_engine
from aslb_coop.engines.balance import rotate_about


@pytest.fixture(scope="module")
def talos():
    return BalanceRobot("talos")


def test_talos_stands_and_recovers_a_10_ns_push_in_mujoco(talos):
    push = Push((100.0, 0.0, 0.0), 0.3, 0.1)     # 10 N s: 0.11 m/s for its 90 kg
    res = balance(BalanceConfig(duration=2.45, pushes=(push,)), make_engine(
        "mujoco", robot="talos"), talos)
    assert not res.fell, res.fall_reason
    assert res.pushes[0]["recovered"] is True
    assert res.com_error_max_m < 0.01
    t, err = res.arrays["t"], np.linalg.norm(res.arrays["com"] - res.arrays["com_ref"], axis=1)
    assert err[t < 0.3].max() < 5e-4                         # standing: well within 5 mm
    assert res.max_torque_ratio <= 1.0 + 1e-9                  # the URDF's effort limits
    assert res.qp_failures == 0
    assert res.slip_max_m < 1e-3 and res.corner_lift_max_m < 5e-4   # no slip, no tipping
    assert res.cop_margin_min_m is not None and res.cop_margin_min_m > -1e-4


def test_talos_stands_in_the_pinocchio_engine_on_its_sole_corners(talos):
    eng = make_engine("pinocchio", robot="talos")
    res = balance(BalanceConfig(duration=0.4), eng, talos)
    assert not res.fell and res.qp_failures == 0
    assert res.com_error_max_m < 1e-3
    st = eng.state()
    total = sum(st.foot_force[c] for c in ("right", "left"))
    assert total == pytest.approx([0.0, 0.0, talos.mass * 9.81], abs=1e-3 * talos.mass * 9.81)
    # the same CoP as the engine's corner forces say, inside each sole
    assert res.cop_margin_min_m is not None and res.cop_margin_min_m > 0.03


def test_solo12_stands_on_its_point_feet_in_mujoco():
    robot = BalanceRobot("solo12")
    res = balance(BalanceConfig(duration=1.0), make_engine("mujoco", robot="solo12"), robot)
    assert not res.fell and res.qp_failures == 0
    assert res.com_error_max_m < 1e-3 and res.slip_max_m < 1e-4
    assert res.max_torque_ratio < 1.0
    assert res.cop_margin_min_m is None       # point feet: no sole


def test_the_fall_check_sees_a_link_on_the_ground_a_low_base_and_a_tilt(talos):
    cfg = BalanceConfig()
    q0 = talos.engine_robot.q_standing
    links = link_clearance(talos)
    assert links.count > 20
    h0 = float(q0[2])
    assert fall_check(talos, links, q0, 0.0, h0, cfg) == ""
    z_low, name = links.lowest(q0)             # the lowest non-foot link (an ankle)
    sunk = q0.copy()
    sunk[2] -= z_low + 1e-3                   # that link 1 mm into the ground
    assert name in fall_check(talos, links, sunk, 0.0, h0, cfg)
    assert "on the ground" in fall_check(talos, links, sunk, 0.0, h0, cfg)
    assert "base height" in fall_check(talos, links, q0, 0.0, 2.0 * h0, cfg)
    tilted = rotate_about(q0, np.zeros(3), pin.utils.rotate("y", np.radians(50)))
    tilted[2] += 1.0                          # in the air, so no link touches
    assert "tilt" in fall_check(talos, links, tilted, 0.0, h0, cfg)


def test_a_fall_stops_the_run_with_its_time_and_reason():
    robot = BalanceRobot("solo12")
    res = balance(BalanceConfig(duration=1.5, pushes=(Push((0.0, 60.0, 0.0), 0.1, 0.3),)),
                  make_engine("mujoco", robot="solo12"), robot)
    assert res.fell and res.fall_time is not None and 0.1 < res.fall_time < 1.5
    assert res.fall_reason
    assert res.arrays["t"][-1] == pytest.approx(res.fall_time)


@pytest.mark.slow
@pytest.mark.parametrize("rate", [250.0, 1000.0])
def test_the_push_recovery_does_not_hang_on_the_control_rate(talos, rate):
    push = Push((0.0, 100.0, 0.0), 0.3, 0.1)
    res = balance(BalanceConfig(duration=2.45, rate=rate, pushes=(push,)),
                  make_engine("mujoco", robot="talos"), talos)
    assert not res.fell and res.pushes[0]["recovered"] is True
    assert res.com_error_max_m < 5e-3 and res.qp_failures == 0
