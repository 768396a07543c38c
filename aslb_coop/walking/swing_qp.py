"""Swing-phase optimisation, eq. (37)-(41): a Bezier curve from the swing foot to the next contact.

Control points P_0..P_{nb-1} in F_B [m]; c_b = [P_0; P_{nb-1}] (fixed: current swing foot and
the initial point of the next contact phase), v_b = the interior points (decision variables).
Samples s_k = k / N, k = 0..N (N = the current phase's Nn, so the foot lands when the next
phase starts); x_s,k = J_bc(k) c_b + J_bv(k) v_b and dx_s/dt = (dJ_bc c_b + dJ_bv v_b) / (N dt).

Cost (41), with our reading of the printed terms:
* Q0 |n0 V - dx_s(0)|^2 and Qf |nf V - dx_s(N)|^2, n0 the unit vector from the foot to the CoM,
  nf from the CoM to the landing point (37), V = |L| / (N dt) so the directions carry a speed,
* Qt sum_k |x_s,k - (x_s,0 + s_k L + 4 h s_k (1 - s_k) e_y)|^2: stay near the straight line L,
  lifted by a clearance bump of apex ``h`` (ours; the printed L - x_s,k mixes a vector and a point).
Bounds (40): interior samples inside the swing leg's foot box.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.qp import solve_walking_qp, violation
from aslb_coop.walking.soft import soften
from coop_common.qp import QpProblem, QpResult


def bernstein(nb: int, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bernstein basis (len(s), nb) of degree nb-1 and its derivative d/ds."""
    s = np.atleast_1d(np.asarray(s, float))
    d = nb - 1
    b = np.stack([comb(d, j) * s**j * (1 - s) ** (d - j) for j in range(nb)], axis=1)
    if d == 0:
        return b, np.zeros_like(b)
    lower = np.stack([comb(d - 1, j) * s**j * (1 - s) ** (d - 1 - j) for j in range(d)], axis=1)
    db = np.zeros_like(b)
    db[:, :-1] -= d * lower
    db[:, 1:] += d * lower
    return b, db


def bezier_maps(nb: int, n: int) -> tuple[np.ndarray, ...]:
    """J_bc, J_bv, dJ_bc, dJ_bv of eq. (39) for samples k = 0..n: shapes (n+1, 3, 6 | 3(nb-2)).

    Derivatives are d/ds; divide by the duration for d/dt.
    """
    s = np.linspace(0.0, 1.0, n + 1)
    b, db = bernstein(nb, s)
    i3 = np.eye(3)
    ends = [0, nb - 1]
    inner = list(range(1, nb - 1))
    jbc = np.einsum("kj,ab->kajb", b[:, ends], i3).reshape(n + 1, 3, 6)
    jbv = np.einsum("kj,ab->kajb", b[:, inner], i3).reshape(n + 1, 3, 3 * len(inner))
    djc = np.einsum("kj,ab->kajb", db[:, ends], i3).reshape(n + 1, 3, 6)
    djv = np.einsum("kj,ab->kajb", db[:, inner], i3).reshape(n + 1, 3, 3 * len(inner))
    return jbc, jbv, djc, djv


@dataclass
class SwingPlan:
    """Optimised swing: positions and velocities at k = 0..N in F_B [m, m/s]."""

    positions: np.ndarray   # (N+1, 3)
    velocities: np.ndarray  # (N+1, 3)
    control_points: np.ndarray  # (nb, 3)
    qp: QpResult
    bound_violation: float
    slack: float = 0.0          # largest bound slack [m] (soft bounds only)


def plan_swing(cfg: WalkConfig, start: np.ndarray, goal: np.ndarray, swing_leg: int,
               n: int, slack_weight: float | None = None) -> SwingPlan:
    """Solve eq. (38)-(41) for a swing of ``n`` intervals from ``start`` to ``goal`` [m, F_B].
    ``slack_weight``: soft bounds (40) (:mod:`.soft`)."""
    nb = cfg.bezier_points
    start, goal = np.asarray(start, float), np.asarray(goal, float)
    jbc, jbv, djc, djv = bezier_maps(nb, n)
    T = n * cfg.dt
    cb = np.concatenate([start, goal])
    com = cfg.com
    L = goal - start
    speed = np.linalg.norm(L) / T
    n0 = com - start
    n0 = n0 / max(np.linalg.norm(n0), 1e-12)
    nf = goal - com
    nf = nf / max(np.linalg.norm(nf), 1e-12)
    nv = jbv.shape[2]
    H = np.zeros((nv, nv))
    g = np.zeros(nv)

    def add(jv: np.ndarray, target: np.ndarray, w: float) -> None:
        nonlocal H, g
        H += 2.0 * w * jv.T @ jv
        g += -2.0 * w * jv.T @ target

    # lift-off / touch-down directions: target - dJ_bc c_b = dJ_bv v_b (times 1/T)
    add(djv[0] / T, n0 * speed - djc[0] @ cb / T, cfg.Q0)
    add(djv[-1] / T, nf * speed - djc[-1] @ cb / T, cfg.Qf)
    s = np.linspace(0.0, 1.0, n + 1)
    for k in range(n + 1):
        ref = start + s[k] * L + np.array([0.0, 4.0 * cfg.swing_height * s[k] * (1 - s[k]), 0.0])
        add(jbv[k], ref - jbc[k] @ cb, cfg.Qt)
    H += 1e-9 * np.eye(nv)
    lo_box, hi_box = cfg.foot_box(swing_leg)
    if n > 1:
        C = jbv[1:-1].reshape(-1, nv)
        off = (jbc[1:-1] @ cb).reshape(-1)
        lo = np.tile(lo_box, n - 1) - off
        hi = np.tile(hi_box, n - 1) - off
    else:
        C, lo, hi = None, None, None
    slack = 0.0
    if slack_weight is not None and C is not None:
        Hs, gs, _, Cs, los, his = soften(H, g, None, C, lo, hi, slack_weight)
        res = solve_walking_qp(QpProblem(Hs, gs, None, None, Cs, los, his,
                                         name="swing_qp.plan_swing_soft"),
                               max_iter=500, max_iter_in=50)
        slack = float(res.x[nv:].max(initial=0.0))
        res.x = res.x[:nv]
    else:
        res = solve_walking_qp(QpProblem(H, g, None, None, C, lo, hi,
                                         name="swing_qp.plan_swing"),
                               max_iter=500, max_iter_in=50)
    vb = res.x
    pos = jbc @ cb + jbv @ vb
    vel = (djc @ cb + djv @ vb) / T
    viol = float(violation(C, vb, lo, hi).max(initial=0.0)) if C is not None else 0.0
    pts = np.vstack([start, vb.reshape(-1, 3), goal])
    return SwingPlan(pos, vel, pts, res, viol, slack)
