"""The agents' Euler dynamics (45) of the force QP, independent of its assembly.

Agents by paper number: 1 body (nv 6), 2 right leg (nv 9), 3 left leg (nv 9), stacked in the
state x_k (24). :func:`recover_torques` reads the active torques off the legs' joint rows;
:func:`dynamics_residual` re-evaluates every agent's equations with the QP's solution (for the
solver's report and the tests). ``p`` is a :class:`aslb_coop.walking.force_qp.ForceProblem`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aslb_coop.walking.force_layout import NODE_OF_LEG, NV, OFF


def recover_torques(p: Any, x, F, W) -> np.ndarray:
    """Active torques (N, 6) [N m] from the legs' joint rows of (45): S' (M a + C x + G - J_A' W
    - J_C' F), exact since S selects those rows (S = [0; I3])."""
    tau = np.zeros((p.N, 6))
    for k in range(p.N):
        for a in (1, 2):
            d = p.dyn[k][a]
            sl = slice(OFF[a], OFF[a] + 9)
            leg = a + 1
            gen = d.M @ (x[k + 1, sl] - x[k, sl]) / p.dt + d.C @ x[k, sl] + d.G
            gen = gen - d.J_interface.T @ W[k, NODE_OF_LEG[leg]]
            if leg == p.contact:
                gen = gen - d.J_contact.T @ F[k]
            tau[k, 3 * a - 3:3 * a] = d.S.T @ gen  # = lstsq(S, gen): S has orthonormal columns
    return tau


def dynamics_residual(p: Any, x, F, W, tau) -> np.ndarray:
    """Max |residual| of every agent's Euler dynamics per interval (N, 3) [N s], independent
    of the QP assembly (for tests and reports)."""
    out = np.zeros((p.N, 3))
    for k in range(p.N):
        for a in range(3):
            d = p.dyn[k][a]
            sl = slice(OFF[a], OFF[a] + NV[a])
            lhs = d.M @ (x[k + 1, sl] - x[k, sl]) + p.dt * (d.C @ x[k, sl] + d.G)
            if a == 0:
                rhs = -d.J_interface.T @ (W[k, 0] + W[k, 1])
            else:
                leg = a + 1
                rhs = d.S @ tau[k, 3 * (leg - 2):3 * (leg - 1)]
                rhs = rhs + d.J_interface.T @ W[k, NODE_OF_LEG[leg]]
                if leg == p.contact:
                    rhs = rhs + d.J_contact.T @ F[k]
            out[k, a] = np.abs(lhs - p.dt * rhs).max()
    return out
