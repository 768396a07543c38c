"""The foot-contact Jacobian J_C of a leg agent alone (eq. 27), without M, C, G.

The stance leg's nominal rates (no-slip, eq. 53) need only J_C at the planned angles; this is
:meth:`~aslb_coop.robots.aslb.agents.AslbAgents.agent_dynamics`'s ``J_contact`` computed with
the same operations in the same order (so equal to the last bit), minus the CRBA, the Coriolis
matrix, the gravity and dT/dt (which also need the velocity).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.robots.aslb.closed_loop import leg_velocity_map


def contact_jacobian(agents, leg: int, q_i: np.ndarray) -> np.ndarray:
    """J_C (3 x 9) of leg agent ``leg`` (2 right, 3 left) at its reduced q_i (10): foot point
    velocity in F_B axes per reduced velocity [m/s per (m/s, rad/s)]."""
    ag = agents.agent(leg)
    if ag.leg is None:
        raise ValueError("the body agent has no foot contact")
    q = np.asarray(q_i, dtype=float).reshape(-1)
    qt = ag.tree_q(q)
    m, d = ag.model, ag.data
    t = np.zeros((m.nv, 9))
    t[:6, :6] = np.eye(6)
    t[ag.theta_iv, 6:] = leg_velocity_map(q[7:10], ag.leg)
    pin.computeJointJacobians(m, d, qt)
    pin.updateFramePlacements(m, d)
    rot = d.oMi[1].rotation
    jw = pin.getFrameJacobian(m, d, ag.foot_frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    return rot.T @ jw[:3] @ t
