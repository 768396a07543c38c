"""``standing_state(robot, engine_or_ground_z)``: a profiled robot standing on its feet.

The SRDF ``standing`` state of the robot's profile (:func:`aslb_coop.wbc.profile.srdf_state`),
pitched rigidly over its feet so that its centre of mass is above them (point feet cannot
hold a moment; :mod:`.balance`) and lowered so that the contact points of the engines
(:class:`~aslb_coop.engines.engine_robot.ContactPoint`) are on the ground ``z = ground_z``.
Zero velocity. Given an engine with a ``rest_depth`` [m] (MuJoCo's soft contacts), the contact
points start that deep. :func:`static_torques`: the actuated torques that hold a state at rest
on its feet. The ASLB keeps its own (``aslb_coop.control.closed_loop_walk.standing_state``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.engines.balance import lower_to_ground
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.errors import InputError
from aslb_coop.wbc.profile import RobotProfile


def _ground_z(engine_or_ground_z) -> float:
    """Where the contact points go [m]: a height, or an engine's ground less its rest depth."""
    if isinstance(engine_or_ground_z, (int, float, np.floating, np.integer)):
        z = float(engine_or_ground_z)
    else:
        top = getattr(engine_or_ground_z, "ground_z", None)
        if top is None:
            raise InputError("standing_state: give an engine or a ground height [m]")
        z = float(top) - float(getattr(engine_or_ground_z, "rest_depth", 0.0))
    if not np.isfinite(z):
        raise InputError(f"standing_state: ground height must be finite, got {z}")
    return z


def standing_state(robot: str | RobotProfile, engine_or_ground_z=0.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) of ``robot`` standing at rest on the ground of an engine (its ``ground_z``) or
    at a ground height [m]; q in the engines' coordinates (free-flyer root)."""
    setup = engine_robot(robot)
    if setup.q_standing is None:
        raise InputError(f"standing_state: robot '{robot}' has its own standing state "
                         "(aslb_coop.control.closed_loop_walk)")
    q = lower_to_ground(setup.q_standing, 0.0, _ground_z(engine_or_ground_z))
    return q, np.zeros(setup.model.nv)


def static_torques(robot: str | RobotProfile, q: np.ndarray, ground_z: float = 0.0
                   ) -> np.ndarray:
    """Actuated torques [N m] (torque order) holding ``q`` at rest on all its contact points:
    the base rows of ``g(q) = S' tau + J' f`` give the least-norm contact forces f (world
    [N]); InputError if they cannot balance gravity (the CoM is not over the feet)."""
    setup = engine_robot(robot)
    sim = setup.sim_model(ground_z)
    m, d = sim.model, sim.data
    q = np.asarray(q, dtype=float)
    g = pin.computeGeneralizedGravity(m, d, q)
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    jac = np.vstack([pin.getFrameJacobian(m, d, f, pin.LOCAL_WORLD_ALIGNED)[:3]
                     for f in sim.feet.values()])
    f = np.linalg.lstsq(jac[:, :6].T, g[:6], rcond=1e-10)[0]
    if np.abs(jac[:, :6].T @ f - g[:6]).max() > 1e-6 * max(1.0, np.abs(g[:6]).max()):
        raise InputError(f"static_torques: robot '{robot}' cannot rest on its feet at this q")
    return (g - jac.T @ f)[sim.act_v]


__all__ = ["standing_state", "static_torques"]
