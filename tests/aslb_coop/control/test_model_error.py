"""The controller's wrong model: masses and CoMs within their bounds, seeded, the engine's
model untouched, a body perturbed alike in every model that holds it."""

import numpy as np
import pytest

from aslb_coop.control.model_error import ModelError, perturb_inertias
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.errors import InputError


def test_masses_and_coms_within_bounds_and_seeded():
    model = engine_robot("bolt").model
    before = [(I.mass, I.lever.copy()) for I in model.inertias]
    err = ModelError(0.1, 0.01, seed=3)
    a, b = perturb_inertias(model, err), perturb_inertias(model, err)
    c = perturb_inertias(model, ModelError(0.1, 0.01, seed=4))
    ratios, shifts = [], []
    for j in range(1, model.njoints):
        m0, c0 = before[j]
        assert model.inertias[j].mass == m0                     # the original is untouched
        ratios.append(a.inertias[j].mass / m0)
        shifts.append(a.inertias[j].lever - c0)
        assert a.inertias[j].mass == b.inertias[j].mass          # same seed, same model
        # the rotational inertia about the CoM scales with the mass
        np.testing.assert_allclose(a.inertias[j].inertia, model.inertias[j].inertia
                                   * ratios[-1], rtol=1e-12)
    ratios, shifts = np.array(ratios), np.array(shifts)
    assert np.all(np.abs(ratios - 1) <= 0.1) and np.abs(ratios - 1).max() > 0.01
    assert np.abs(shifts).max() <= 0.01 and np.abs(shifts).max() > 1e-3
    assert any(c.inertias[j].mass != a.inertias[j].mass for j in range(1, model.njoints))


def test_a_body_is_perturbed_alike_in_every_model():
    from aslb_coop.control.walk_robot import AslbWalkRobot

    err = ModelError(0.1, 0.01, seed=1)
    r = AslbWalkRobot(0.0, err)
    tree = r.wm.model
    for ag in r.wm.agents.agents[1:]:
        j = ag.model.getJointId(f"{ag.leg}_theta1")
        jt = tree.getJointId(f"{ag.leg}_theta1")
        assert ag.model.inertias[j].mass == pytest.approx(tree.inertias[jt].mass, rel=1e-12)
    truth = AslbWalkRobot(0.0)
    assert truth.wm.model.inertias[1].mass != tree.inertias[1].mass


@pytest.mark.parametrize("kw", [{"mass": -0.1}, {"mass": 1.0}, {"com": -0.01},
                                {"mass": float("nan")}])
def test_bad_model_errors_are_refused(kw):
    with pytest.raises(InputError):
        ModelError(**kw)
