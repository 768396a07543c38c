"""aslb_coop.symbolic.agent_dynamics: every agent's M, C v, G and node Jacobians (SX, from the
compiled Pinocchio) against the numeric Pinocchio calls on the agent's model, to 1e-10."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.core.split import split_model
from aslb_coop.robots.loading import load_model
from aslb_coop.symbolic import agent_dynamics

TOL = 1e-10


@pytest.mark.parametrize("robot", ["bolt", "talos"])
def test_agent_dynamics_equal_pinocchio(robot):
    split = split_model(load_model(robot))
    dyn = agent_dynamics(split)
    assert [d.name for d in dyn] == [a.name for a in split.agents]
    rng = np.random.default_rng(8)
    for a, d in zip(split.agents, dyn, strict=True):
        m, da = a.model, a.model.createData()
        assert (d.nq, d.nv) == (m.nq, m.nv)
        q = pin.integrate(m, pin.neutral(m), rng.normal(size=m.nv))
        v = rng.normal(size=m.nv)
        np.testing.assert_allclose(np.array(d.M(q)), a.mass_matrix(q), atol=TOL)
        cv = pin.computeCoriolisMatrix(m, da, q, v) @ v
        np.testing.assert_allclose(np.array(d.Cv(q, v)).ravel(), cv, atol=TOL)
        g = pin.computeGeneralizedGravity(m, da, q)
        np.testing.assert_allclose(np.array(d.G(q)).ravel(), g, atol=TOL)
        assert sorted(d.interfaces) == sorted(a.node_frames)
        pin.computeJointJacobians(m, da, q)
        pin.updateFramePlacements(m, da)
        for node, fid in a.node_frames.items():
            j = pin.getFrameJacobian(m, da, fid, pin.LOCAL)
            np.testing.assert_allclose(np.array(d.interfaces[node](q)), j, atol=TOL)
        assert all(n > 0 for n in d.instructions().values())


def test_interface_jacobian_of_a_child_is_its_root():
    """A child agent's interface frame sits on its free-flyer root: J = [I6, 0]."""
    split = split_model(load_model("bolt"))
    a, d = split.agents[1], agent_dynamics(split)[1]
    q = pin.neutral(a.model)
    j = np.array(d.interfaces[a.nodes[0]](q))
    np.testing.assert_allclose(j[:, :6], np.eye(6), atol=1e-14)
    np.testing.assert_allclose(j[:, 6:], 0.0, atol=1e-14)
