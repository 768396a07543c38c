"""Impact-aware touchdown: the landing velocity whose plastic impact impulse is normal.

At a rigid touchdown the landing foot's velocity v- [m/s] is stopped by the impulse
P = -Lambda v- [N s], where Lambda (3 x 3) is the landing foot's block of
(J M^-1 J^T)^+ over every row held during the impact (loop closures, the stance foot, the
landing foot). A vertical landing gives a tangential impulse whenever Lambda has off-diagonal
terms (the leg's inertia coupling), and a tangential/normal ratio above mu makes the new foot
slide from its first instant. Landing along v- = -v_down w / w_z with w = Lambda^-1 e_z makes P
normal (P = v_down / w_z e_z), with a friction margin that tolerates velocity errors of the
order of |Lambda_t| / P_n.
"""

from __future__ import annotations

import numpy as np

from aslb_coop.simulate.model import SimModel, evaluate_positions


def landing_inertia(sim: SimModel, q: np.ndarray, landing: str, stance: tuple[str, ...],
                    on: str | None = None) -> np.ndarray:
    """Lambda (3 x 3) [kg] of ``landing`` at the tree configuration q, closures and the
    ``stance`` feet held: -impulse on the foot ``on`` (default: the landing foot) per landing
    velocity."""
    M, J_cl, _, J_foot, _ = evaluate_positions(sim, q)
    J = np.vstack([J_cl] + [J_foot[leg] for leg in stance] + [J_foot[landing]])
    MinvJT = np.linalg.solve(M, J.T)
    Gp = np.linalg.pinv(J @ MinvJT, rcond=1e-10)
    if on is None or on == landing:
        return Gp[-3:, -3:]
    k = J_cl.shape[0] + 3 * stance.index(on)
    return Gp[k:k + 3, -3:]


def normal_impulse_velocity(lam: np.ndarray, v_down: float, v_max: float) -> np.ndarray:
    """Landing velocity [m/s] (world) descending at ``v_down`` whose impulse is normal; its
    horizontal part is clipped to ``v_max`` [m/s] (returns vertical landing if Lambda is not
    positive definite)."""
    w = np.linalg.solve(lam, np.array([0.0, 0.0, 1.0]))
    if not (np.all(np.isfinite(w)) and w[2] > 1e-12):
        return np.array([0.0, 0.0, -v_down])
    v = -v_down * w / w[2]
    n = float(np.hypot(v[0], v[1]))
    if n > v_max:
        v[:2] *= v_max / n
    return v


__all__ = ["landing_inertia", "normal_impulse_velocity"]
