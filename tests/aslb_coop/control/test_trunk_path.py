"""Why the bipeds drift with a wrong model and the opt-in trunk path task that holds them:
the per-step integral's stability bound against its own recursion, and a short MuJoCo walk
of the ASLB with the controller's model wrong, drifting sideways without the task and not
with it."""

import numpy as np
import pytest

from aslb_coop.control.gait import GaitConfig, TaskGains
from aslb_coop.control.trunk_path import critical_gain, integral_loop_radius, with_trunk_path


def _recursion_growth(gain: float, delay: int, steps: int = 2000) -> float:
    """|b| after ``steps`` of b_{k+1} = b_k - gain b_{k-delay} from b = 1 (iterated)."""
    b = [1.0] * (delay + 1)
    for _ in range(steps):
        b.append(b[-1] - gain * b[-1 - delay])
    return float(np.max(np.abs(b[-delay - 1:])))


@pytest.mark.parametrize("delay", [1, 2, 3])
def test_the_critical_gain_is_where_the_iterated_integral_stops_converging(delay):
    g = critical_gain(delay)
    assert integral_loop_radius(g, delay) == pytest.approx(1.0, abs=1e-7)
    assert _recursion_growth(0.95 * g, delay) < 1e-2      # below it the error dies out
    assert _recursion_growth(1.05 * g, delay) > 1e2       # above it, it grows
    # the per-step factor of the iterated recursion is the spectral radius
    rho = integral_loop_radius(0.8 * g, delay)
    ratio = (_recursion_growth(0.8 * g, delay, 300) / _recursion_growth(0.8 * g, delay, 200))
    assert ratio ** (1 / 100) == pytest.approx(rho, rel=2e-2)


def test_the_aslb_speed_integral_sits_at_its_stability_bound():
    """The ASLB's per-step speed gain, two steps late, leaves 1 % a step of damping."""
    g = GaitConfig().speed_gain
    assert 0.95 < g / critical_gain(2) < 1.0
    assert integral_loop_radius(g, 2) > 0.99


def test_the_trunk_task_is_opt_in():
    assert GaitConfig().gains.w_velocity == 0.0 == TaskGains().w_velocity
    on = with_trunk_path(GaitConfig())
    assert on.gains.w_velocity == 10.0 and on.gains.kp_path == 8.0
    assert on.speed_gain == pytest.approx(0.5 * critical_gain(2))
    assert on.lateral_speed_gain == GaitConfig().lateral_speed_gain
    assert integral_loop_radius(on.speed_gain, 2) < 0.85
    both = with_trunk_path(GaitConfig(), step_gain=None, lateral_step_gain=0.2)
    assert both.speed_gain == GaitConfig().speed_gain and both.lateral_speed_gain == 0.2
    assert on.gains.kp_att == GaitConfig().gains.kp_att and on.u_ref == GaitConfig().u_ref


@pytest.mark.slow
def test_the_trunk_path_task_removes_the_wrong_models_lateral_drift():
    """ASLB, sensors and estimator, the controller's masses +-10 % and CoMs +-1 cm (the walk
    sweep's run 1 of seed 0), 12 steps at 0.13 m/s: without the task the CoM ends more than
    2 cm off its path sideways, with it less than 1 cm."""
    from aslb_coop.control.closed_loop_walk import ClosedLoopConfig, walk_closed_loop
    from aslb_coop.control.model_error import ModelError
    from aslb_coop.control.sensors import SensorParams
    from aslb_coop.engines.factory import make_engine

    def drift(gait):
        cfg = ClosedLoopConfig(gait=gait, steps=12, seed=100003 * 0 + 1,
                               model_error=ModelError(0.1, 0.01, 1), sensors=SensorParams())
        res = walk_closed_loop(cfg, make_engine("mujoco", mu=0.7))
        assert not res.fell and res.steps_completed == 12
        return res.lateral_drift_m

    gait = GaitConfig(u_ref=(0.1313, 0.0, 0.0))
    assert drift(gait) > 0.02
    assert drift(with_trunk_path(gait)) < 0.01
