"""The actuator model: the command's delay in ticks and the friction's closed form."""

import numpy as np
import pytest

from aslb_coop.engines.actuators import ActuatorParams, Actuators, joint_friction
from aslb_coop.errors import InputError


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_commands_arrive_delay_ticks_late(delay):
    act = Actuators(ActuatorParams(delay=delay, coulomb=0.0, viscous=0.0))
    out = [act(np.array([float(k), -float(k)]), np.zeros(2))[0] for k in range(1, 8)]
    # the first command is held until the line is full, then k - delay
    assert out == [float(max(k - delay, 1)) for k in range(1, 8)]


def test_friction_is_smooth_coulomb_plus_viscous_and_opposes_motion():
    p = ActuatorParams(delay=0, coulomb=0.05, viscous=0.02, v_scale=0.05)
    qd = np.array([-3.0, -0.05, 0.0, 0.01, 2.0])
    f = joint_friction(qd, p)
    np.testing.assert_allclose(f, -0.05 * np.tanh(qd / 0.05) - 0.02 * qd, rtol=0, atol=1e-15)
    assert np.all(f * qd <= 0) and f[2] == 0.0
    assert f[4] == pytest.approx(-0.05 - 0.04, rel=1e-6)       # saturated Coulomb + viscous
    assert f[1] == pytest.approx(-0.05 * np.tanh(-1.0) + 0.001)  # the tanh at one scale
    act = Actuators(p)
    np.testing.assert_allclose(act(np.ones(5), qd), 1.0 + f)


@pytest.mark.parametrize("kw", [{"delay": -1}, {"coulomb": -0.1}, {"viscous": float("nan")},
                                {"v_scale": 0.0}])
def test_bad_actuator_parameters_are_refused(kw):
    with pytest.raises(InputError):
        ActuatorParams(**kw)
