"""CasADi-typed Pinocchio (the compiled extension) against the numeric Pinocchio calls, to
1e-10 at random states, for robots of the catalog and an agent of a split."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.core.split import split_model
from aslb_coop.robots.loading import load_model
from coop_common.errors import InputError
from coop_common.native import extension
from coop_common.pinocchio_casadi import frame_functions, model_functions

TOL = 1e-10


def _state(model: pin.Model, rng: np.random.Generator):
    q = pin.integrate(model, pin.neutral(model), rng.normal(size=model.nv))
    return q, rng.normal(size=model.nv), rng.normal(size=model.nv)


def _models():
    talos = load_model("talos")
    split = split_model(talos)
    return {"bolt": load_model("bolt"), "talos": talos, "talos_leg_agent": split.agents[1].model,
            "humanoid": pin.buildSampleModelHumanoid(True)}


MODELS = _models()


def _np(x) -> np.ndarray:
    return np.array(x, dtype=float)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_dynamics_equal_pinocchio(name):
    model = MODELS[name]
    data = model.createData()
    fs = model_functions(model)
    cv = fs.cv()
    rng = np.random.default_rng(4)
    for _ in range(3):
        q, v, tau = _state(model, rng)
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        g = pin.computeGeneralizedGravity(model, data, q)
        c = pin.computeCoriolisMatrix(model, data, q, v)
        checks = [
            (fs.crba(q), m),
            (fs.rnea(q, v, tau), pin.rnea(model, data, q, v, tau)),
            (fs.nle(q, v), pin.nonLinearEffects(model, data, q, v)),
            (fs.gravity(q), g),
            (fs.coriolis(q, v), c),
            (cv(q, v), c @ v),
        ]
        if model.inertias[1].mass > 0:  # an agent's massless interface root: ABA is singular
            checks.append((fs.aba(q, v, tau), pin.aba(model, data, q, v, tau)))
        for got, want in checks:
            want = np.asarray(want)
            np.testing.assert_allclose(_np(got).reshape(want.shape), want, rtol=0, atol=TOL)


@pytest.mark.parametrize("name", ["bolt", "talos_leg_agent"])
def test_frames_equal_pinocchio(name):
    model = MODELS[name]
    data = model.createData()
    frames = [f.name for f in model.frames][-3:]
    rng = np.random.default_rng(5)
    for ref, pref in [("local", pin.LOCAL), ("world", pin.WORLD),
                      ("local_world_aligned", pin.LOCAL_WORLD_ALIGNED)]:
        fs = frame_functions(model, frames, ref)
        q, _, _ = _state(model, rng)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for fname, f in fs.items():
            fid = model.getFrameId(fname)
            p, r, j = (_np(x) for x in f(q))
            np.testing.assert_allclose(p.ravel(), data.oMf[fid].translation, atol=TOL)
            np.testing.assert_allclose(r, data.oMf[fid].rotation, atol=TOL)
            np.testing.assert_allclose(j, pin.getFrameJacobian(model, data, fid, pref), atol=TOL)


def test_functions_are_symbolic_and_differentiable():
    """They compose and differentiate like any SX function: d aba / d tau is M^-1."""
    model = MODELS["bolt"]
    data = model.createData()
    fs = model_functions(model)
    q, v, tau = _state(model, np.random.default_rng(6))
    t = ca.SX.sym("t", model.nv)
    dadt = ca.Function("d", [t], [ca.jacobian(fs.aba(ca.DM(q), ca.DM(v), t), t)])
    np.testing.assert_allclose(_np(dadt(tau)), pin.computeMinverse(model, data, q), atol=1e-9)


def test_extension_matches_the_installed_versions():
    ext = extension()
    import casadi

    assert (ext.pinocchio_version, ext.casadi_version) == (pin.__version__, casadi.__version__)


def test_bad_input():
    with pytest.raises(InputError):
        model_functions(pin.Model())
    with pytest.raises(InputError):
        frame_functions(MODELS["bolt"], ["no_such_frame"])
    with pytest.raises(InputError):
        frame_functions(MODELS["bolt"], [0], "sideways")
