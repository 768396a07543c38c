"""Nominal trajectories for the force QP (Sec. 5.3): agent states from the contact and swing
plans, and the nominal forces "substituting q_a and x_i into the agent dynamics" (Sec. 6).

Agent states (:mod:`aslb_coop.robots.aslb.agents`): body q = [xyz, quat xyzw],
v = [v_B, omega] in F_B; leg q = [body q, theta0, theta1, theta3], v = [body v, active rates].
"""

from __future__ import annotations

import numpy as np

from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.walking.force_layout import NODE_OF_LEG, NX, OFF

LEG_NAME = {2: "right", 3: "left"}


def agent_states(base_q: np.ndarray, x: np.ndarray, th_r: np.ndarray, th_l: np.ndarray):
    """[(q_1, v_1), (q_2, v_2), (q_3, v_3)] from the stacked state x (24) and the angles."""
    return [(base_q, x[0:6]), (np.r_[base_q, th_r], x[6:15]), (np.r_[base_q, th_l], x[15:24])]


def leg_rates_stance(j_contact, x_body: np.ndarray) -> np.ndarray:
    """Active rates of a stance leg from no-slip (53): J_C [x_B; qd] = 0 [rad/s]; ``j_contact``
    the leg's J_C (3 x 9) or its AgentDynamics."""
    j = getattr(j_contact, "J_contact", j_contact)
    return np.linalg.solve(j[:, 6:9], -j[:, 0:6] @ x_body)


def leg_rates_swing(theta: np.ndarray, leg: int, foot_vel: np.ndarray) -> np.ndarray:
    """Active rates realising a foot velocity relative to F_B [rad/s] (eq. 27)."""
    return np.linalg.solve(kin.foot_jacobian(theta, LEG_NAME[leg]), foot_vel)


def nominal_wrenches(dt: float, dyn_k, x_k: np.ndarray, x_k1: np.ndarray, contact: int,
                     consensus: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares F_C (3), W (4, 6), tau (6) of one interval at nominal states (eq. 45, 26)."""
    nvar = 3 + 24 + 6
    rows, rhs = [], []
    sizes = (6, 9, 9)
    for a in range(3):
        d = dyn_k[a]
        sl = slice(OFF[a], OFF[a] + sizes[a])
        lhs = d.M @ (x_k1[sl] - x_k[sl]) / dt + d.C @ x_k[sl] + d.G
        m = np.zeros((sizes[a], nvar))
        if a == 0:
            m[:, 3:9] = -d.J_interface.T
            m[:, 9:15] = -d.J_interface.T
        else:
            leg = a + 1
            node = NODE_OF_LEG[leg]
            m[:, 3 + 6 * node:9 + 6 * node] = d.J_interface.T
            m[:, 27 + 3 * (leg - 2):30 + 3 * (leg - 2)] = d.S
            if leg == contact:
                m[:, 0:3] = d.J_contact.T
        rows.append(m)
        rhs.append(lhs)
    cons = np.zeros((consensus.shape[0], nvar))
    cons[:, 3:27] = consensus
    rows.append(1e3 * cons)
    rhs.append(np.zeros(consensus.shape[0]))
    sol, *_ = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)
    return sol[0:3], sol[3:27].reshape(4, 6), sol[27:33]


def stacked(x_body: np.ndarray, qd_r: np.ndarray, qd_l: np.ndarray) -> np.ndarray:
    """Stacked state (24) with the legs' root rates equal to the body's (consensus 26)."""
    x = np.zeros(NX)
    x[0:6] = x_body
    x[6:12] = x_body
    x[12:15] = qd_r
    x[15:21] = x_body
    x[21:24] = qd_l
    return x
