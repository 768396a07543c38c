"""Lumped closed-loop ASLB dynamics (eq. 21-22) against pinocchio.constraintDynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.errors import InputError
from aslb_coop.robots.aslb import closed_loop as cl
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS, LOOP_CLOSURES, PARAMS


def random_active_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Random base pose and velocity, feet within 4 cm of the initial ones, random rates."""
    q = [pin.SE3ToXYZQUAT(pin.SE3.Random())]
    for leg in LEGS:
        q.append(kin.inverse_kinematics(INITIAL_FEET[leg] + rng.uniform(-0.04, 0.04, 3), leg))
    return np.concatenate(q), rng.standard_normal(12)


def test_loop_constraints_declared_once_and_built():
    model = cl.tree_model()
    cms = cl.loop_constraint_models(model)
    assert len(cms) == len(LOOP_CLOSURES) == 2
    for cm, lc in zip(cms, LOOP_CLOSURES, strict=True):
        assert cm.type == pin.ContactType.CONTACT_3D
        assert cm.joint1_id == model.frames[model.getFrameId(lc.frame_a)].parentJoint
        assert cm.joint2_id == model.frames[model.getFrameId(lc.frame_b)].parentJoint


def test_velocity_map_spans_loop_constraint_nullspace(rng):
    model = cl.tree_model()
    data = model.createData()
    for _ in range(5):
        qa, _ = random_active_state(rng)
        q = cl.active_to_tree(qa, model)
        t = cl.velocity_map(qa, model)
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        for lc in LOOP_CLOSURES:
            ja, jb = (pin.getFrameJacobian(model, data, model.getFrameId(f),
                                           pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)[:3]
                      for f in (lc.frame_a, lc.frame_b))
            assert np.max(np.abs((ja - jb) @ t)) <= 1e-12
        np.testing.assert_allclose(cl.tree_to_active(q, model), qa, atol=1e-15)


def test_velocity_map_dot_vs_finite_differences(rng):
    qa, va = random_active_state(rng)
    h = 1e-6
    step = np.r_[np.zeros(7), va[6:]]  # T does not depend on the base pose
    fd = (cl.velocity_map(qa + h * step) - cl.velocity_map(qa - h * step)) / (2 * h)
    np.testing.assert_allclose(cl.velocity_map_dot(qa, va), fd, atol=1e-7)


def test_lumped_accelerations_equal_constraint_dynamics(rng):
    worst = 0.0
    for _ in range(6):
        qa, va = random_active_state(rng)
        tau = rng.uniform(-2.0, 2.0, 6)
        forces = {leg: rng.uniform(-20.0, 20.0, 3) for leg in LEGS}
        a = cl.lumped_forward_dynamics(qa, va, tau, forces)
        dyn = cl.lumped_dynamics(qa, va)
        ddq = cl.constraint_forward_dynamics(qa, va, tau, forces)
        worst = max(worst, np.max(np.abs(dyn.T @ a + dyn.Tdot @ va - ddq)))
    assert worst <= 1e-8


def test_mass_matrix_spd_and_mdot_minus_2c_skew(rng):
    qa, va = random_active_state(rng)
    dyn = cl.lumped_dynamics(qa, va)
    assert dyn.M.shape == (12, 12) and dyn.S.shape == (12, 6)
    assert np.min(np.linalg.eigvalsh(dyn.M)) > 0
    h = 1e-6
    base_p = pin.integrate(cl.tree_model(), cl.active_to_tree(qa), h * dyn.T @ va)[:7]
    base_m = pin.integrate(cl.tree_model(), cl.active_to_tree(qa), -h * dyn.T @ va)[:7]
    qp = np.r_[base_p, qa[7:] + h * va[6:]]
    qm = np.r_[base_m, qa[7:] - h * va[6:]]
    mdot = (cl.lumped_dynamics(qp, va).M - cl.lumped_dynamics(qm, va).M) / (2 * h)
    skew = mdot - 2 * dyn.C
    np.testing.assert_allclose(skew + skew.T, 0.0, atol=1e-6)


def test_gravity_is_total_weight_on_the_base(rng):
    qa, va = random_active_state(rng)
    dyn = cl.lumped_dynamics(qa, va)
    rot = pin.XYZQUATToSE3(qa[:7]).rotation
    weight = PARAMS.total_mass * 9.81
    np.testing.assert_allclose(dyn.G[:3], rot.T @ np.array([0.0, 0.0, weight]), atol=1e-9)


def test_bad_inputs_raise():
    with pytest.raises(InputError):
        cl.velocity_map(np.zeros(5))
    qa = np.r_[0, 0, 0, 0, 0, 0, 1.0, kin.inverse_kinematics(INITIAL_FEET["right"], "right"),
               kin.inverse_kinematics(INITIAL_FEET["left"], "left")]
    with pytest.raises(InputError):
        cl.velocity_map_dot(qa, np.full(12, np.nan))
    with pytest.raises(InputError):
        cl.tree_torque(np.zeros(4))
