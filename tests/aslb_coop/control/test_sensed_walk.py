"""Walking on the sensors alone: the base estimator against the engine's truth, contacts
detected without the engine's flags, and the CLI's checks of the new flags."""

import numpy as np
import pytest

from aslb_coop.control import ClosedLoopConfig, GaitConfig, walk_closed_loop
from aslb_coop.control.sensors import SensorParams
from aslb_coop.control.split_walk_robot import SplitWalkRobot, biped_gait
from aslb_coop.engines import make_engine
from tests.conftest import assert_one_line_error


def _walk(robot: str, steps: int = 8, **kw):
    if robot == "aslb":
        cfg = ClosedLoopConfig(steps=steps, gait=GaitConfig(u_ref=(0.1, 0.0, 0.0)), **kw)
        return walk_closed_loop(cfg, make_engine("mujoco", mu=0.7))
    rb = SplitWalkRobot("bolt")
    cfg = ClosedLoopConfig(steps=steps, gait=biped_gait(rb, u_ref=(0.1, 0.0, 0.0)), **kw)
    return walk_closed_loop(cfg, make_engine("mujoco", robot="bolt"), rb)


@pytest.mark.parametrize("robot", ["aslb", "bolt"])
def test_walks_on_the_estimate(robot):
    res = _walk(robot, sensors=SensorParams(), seed=1)
    assert not res.fell and res.steps_completed == 8, res.fall_reason
    e = res.estimator
    assert res.sensors == "estimated"
    assert e["velocity_rms"] <= 0.02 and e["drift_percent"] <= 5.0, e
    # recomputed from the logs: the estimate is not the truth, and close to it
    dv = np.linalg.norm(res.arrays["est_v_est"] - res.arrays["est_v_true"], axis=1)
    assert np.sqrt(np.mean(dv**2)) == pytest.approx(e["velocity_rms"], rel=1e-9)
    assert dv.max() > 1e-4
    # the detected contacts agree with the engine's (which the estimator never reads)
    agree = (res.arrays["est_contact_est"] == res.arrays["contact"]).mean()
    assert agree > 0.9


def test_ideal_mode_reads_the_engine():
    res = _walk("bolt", steps=3, sensors=SensorParams(ideal=True))
    assert res.sensors == "ideal" and res.estimator == {} and not res.fell


@pytest.mark.parametrize("flags,contains", [
    (["--sensors", "default,gyro_noise=-1"], "gyro_noise"),
    (["--sensors", "imu"], "--sensors"),
    (["--friction", "0.05"], "--friction"),
    (["--friction", "-1,0"], "--friction"),
    (["--mass-error", "-0.1"], "--mass-error"),
    (["--motor-delay", "-1"], "--motor-delay"),
    (["--controller-mu", "0"], "--controller-mu"),
])
def test_bad_flags_exit_2_in_one_line(aslb_cli, tmp_path, flags, contains):
    out = tmp_path / "w"
    res = aslb_cli("walk", "--simulate", "--steps", "2", *flags, "--out", out)
    assert_one_line_error(res, 2, contains)
    assert not out.exists()
