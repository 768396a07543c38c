"""Distributed exact solve of the three reduced ASLB agents (divide and conquer, eq. 28).

The legs of :mod:`aslb_coop.aslb_agents` carry their 5R closure in their coordinates, so they
are not Pinocchio trees; their eq. (28) terms (``M_i`` positive definite, ``C_i v_i + G_i -
S_i tau_i - J_C,i' F_C,i``) come from ``AslbAgents.agent_dynamics``. Each leg condenses onto its
root, which duplicates the base at F_B (``J_A = [I6 0]``)::

    W = IA a_1 + b,   IA = M_ff - M_fj M_jj^-1 M_jf,   b = h_f - M_fj M_jj^-1 h_j

and sends ``(IA, b)`` (6x6, 6) up its graph edge; the body solves
``(M_1 + sum IA) a_1 = -h_1 - sum b`` (6x6) and sends ``a_1`` down; each leg then gets its
active accelerations ``a_j = -M_jj^-1 (h_j + M_jf a_1)`` and the wrench ``W`` the body applies on
it at F_B (the convention of :mod:`aslb_coop.aslb_coupled`).
"""

from __future__ import annotations

import time
from typing import cast

import numpy as np

from .aslb_agents import AslbAgents
from .aslb_coupled import AslbCoupledResult
from .exceptions import InputError, SolverError


def _leg_bias(dyn, v, tau, force) -> np.ndarray:
    h = dyn.C @ v + dyn.G - dyn.S @ tau
    if force is not None:
        f = np.asarray(force, dtype=float).reshape(-1)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise InputError("foot forces must be 3 finite numbers [N]")
        h = h - dyn.J_contact.T @ f
    return h


def aslb_distributed_forward_dynamics(agents: AslbAgents, q_a, v_a, tau,
                                      foot_forces: dict[str, np.ndarray] | None = None
                                      ) -> AslbCoupledResult:
    """Accelerations of the three agents and the body-on-leg wrenches at F_B [N; N m]."""
    t0 = time.perf_counter()
    t = np.asarray(tau, dtype=float).reshape(-1)
    if t.shape != (6,) or not np.all(np.isfinite(t)):
        raise InputError("tau must hold 6 finite active torques [N m]")
    states = agents.split_state(q_a, v_a)
    body = agents.agent_dynamics(1, *states[0])
    m_bar = body.M.copy()
    rhs = -(body.C @ states[0][1] + body.G)
    legs = []
    for k, tau_k in ((2, t[:3]), (3, t[3:])):
        dyn = agents.agent_dynamics(k, *states[k - 1])
        leg = cast(str, agents.agents[k - 1].leg)
        h = _leg_bias(dyn, states[k - 1][1], tau_k, (foot_forces or {}).get(leg))
        m = dyn.M
        x = np.linalg.solve(m[6:, 6:], np.column_stack([m[6:, :6], -h[6:]]))
        ia = m[:6, :6] - m[:6, 6:] @ x[:, :6]
        b = h[:6] + m[:6, 6:] @ x[:, 6]
        m_bar += ia
        rhs -= b
        legs.append((leg, x, ia, b))
    a1 = np.linalg.solve(m_bar, rhs)
    accels, wrenches = [a1], {}
    for leg, x, ia, b in legs:
        accels.append(np.r_[a1, x[:, 6] - x[:, :6] @ a1])
        wrenches[leg] = ia @ a1 + b
    a = np.r_[a1, accels[1][6:], accels[2][6:]]
    if not np.all(np.isfinite(a)):
        raise SolverError("ASLB distributed dynamics", "nan", "non-finite accelerations")
    res = max(float(np.max(np.abs(ai[:6] - a1))) for ai in accels[1:])
    return AslbCoupledResult(a=a, agent_accels=accels, wrenches=wrenches, consensus_residual=res,
                             status="solved", solve_ms=1e3 * (time.perf_counter() - t0))
