"""The ASLB's hook into the generic whole-body QP (:mod:`aslb_coop.wbc`).

The three agents of the reduced split (passive joints eliminated through T, eq. 4): the body
(6) and two legs (6 + 3 active joints). Both nodes of the body sit at F_B, so each cut's
consensus rows are ``a_1 - a_i[:6] = 0`` (J_A = [I6 0], no drift). The feet are point
contacts with world forces; the six torques drive each leg's three active joints. The lumped
robot of the same terms is the active-coordinate model of eq. (21) (one agent, no cut).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.robots.aslb.closed_loop import active_to_tree, lumped_dynamics, tree_model
from aslb_coop.robots.aslb.params import LEGS, foot_frame
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.profile import PROFILES
from aslb_coop.wbc.terms import ContactTerms, ModelTerms


def aslb_layout() -> WbcLayout:
    """x = [a_1 (6), a_2 (9), a_3 (9), W_r, W_l, F_r, F_l, tau (6)] (48 variables)."""
    contacts = list(PROFILES["aslb"].contacts)
    return WbcLayout([6, 9, 9], [(0, 1), (0, 2)], contacts, [1, 2],
                     [(k, d) for k in (1, 2) for d in (6, 7, 8)])


def aslb_consensus() -> tuple[np.ndarray, np.ndarray]:
    """(12, 24) rows ``a_1 - a_i[:6]`` per leg, zero rhs (eq. 26 with both nodes at F_B)."""
    A = np.zeros((12, 24))
    for e, start in enumerate((6, 15)):
        A[6 * e:6 * e + 6, 0:6] = np.eye(6)
        A[6 * e:6 * e + 6, start:start + 6] = -np.eye(6)
    return A, np.zeros(12)


def aslb_terms(M: list[np.ndarray], b: list[np.ndarray], Jc_world: dict[str, np.ndarray],
               drift: dict[str, np.ndarray], v_foot: dict[str, np.ndarray],
               p_foot: dict[str, np.ndarray]) -> ModelTerms:
    """Model terms from the three agents' eq. (28) terms and the feet (world frame)."""
    A, rhs = aslb_consensus()
    contacts = [ContactTerms(leg, k + 1, "point", Jc_world[leg], drift[leg], v_foot[leg],
                             p_foot[leg]) for k, leg in enumerate(LEGS)]
    return ModelTerms(list(M), list(b), A, rhs, contacts)


def aslb_lumped_layout() -> WbcLayout:
    """The lumped robot in active coordinates: one agent (12), no cut."""
    return WbcLayout([12], [], list(PROFILES["aslb"].contacts), [0, 0],
                     [(0, d) for d in range(6, 12)])


def aslb_lumped_terms(q_a: np.ndarray, v_a: np.ndarray) -> ModelTerms:
    """Eq. (21) terms M, C v + G and the feet's world Jacobians and drifts (at ddq = Tdot v)."""
    model = tree_model()
    data = model.createData()
    dyn = lumped_dynamics(q_a, v_a, model)
    q = active_to_tree(q_a, model)
    v = dyn.T @ v_a
    pin.forwardKinematics(model, data, q, v, dyn.Tdot @ v_a)
    pin.updateFramePlacements(model, data)
    contacts = []
    for leg in LEGS:
        f = model.getFrameId(foot_frame(leg))
        contacts.append(ContactTerms(
            leg, 0, "point", dyn.J_feet[leg],
            pin.getFrameClassicalAcceleration(model, data, f, pin.LOCAL_WORLD_ALIGNED).linear,
            pin.getFrameVelocity(model, data, f, pin.LOCAL_WORLD_ALIGNED).linear,
            data.oMf[f].translation.copy()))
    return ModelTerms([dyn.M], [dyn.bias(v_a)], np.zeros((0, 12)), np.zeros(0), contacts)


__all__ = ["aslb_consensus", "aslb_layout", "aslb_lumped_layout", "aslb_lumped_terms",
           "aslb_terms"]
