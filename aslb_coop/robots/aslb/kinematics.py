"""ASLB leg kinematics: 5R closure, passive Jacobian, forward and inverse kinematics (Sec. 4.2).

Frames and angles as in :mod:`aslb_coop.robots.aslb.params`.
``theta_active = [theta0, theta1, theta3]`` [rad]; positions [m] in F_B.  The printed
equations contain typos; the derivations used here:

* eq. (2), both chains to v [F_S]:  r_v1 = a12 + a2 u(th1) + a3 u(th12),
  r_v2 = a14 + a4 u(th3) + a5 u(th34), with u(t) = [cos t, sin t, 0] (the paper repeats a2).
* eq. (5)-(7): a5 u(th34) = D + a3 u(th12), D = a12 - a14 + a2 u(th1) - a4 u(th3); squaring,
  2 a3 (D_x cos th12 + D_y sin th12) = a5^2 - a3^2 - |D|^2, i.e. A cos + B sin = E.
* eq. (8): with T12 = tan(th12/2): (E + A) T12^2 - 2 B T12 + (E - A) = 0.  We evaluate the same
  root in phase form th12 = atan2(B, A) - s acos(E / hypot(A, B)) (no pole at th12 = pi), where
  s = sign cross(u12, u34)_z is the declared assembly mode (cross(u12, D) = -s |D| sin(acos .)).
* eq. (9): th34 = atan2(D_y + a3 sin th12, D_x + a3 cos th12).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from aslb_coop.errors import InputError, UnreachableTargetError
from aslb_coop.robots.aslb.params import PARAMS, Branch, LegGeometry
from aslb_coop.robots.aslb.urdf import tree_model

__all__ = [
    "ClosureFailure",
    "foot_jacobian",
    "foot_position",
    "inverse_kinematics",
    "passive_angles",
    "passive_angles_closed_form",
    "passive_jacobian",
    "passive_jacobian_closed_form",
    "rot_x",
    "rot_z",
    "tree_configuration",
]


class ClosureFailure(UnreachableTargetError):
    """Active angles for which the 5R loop cannot close (|E| > hypot(A, B) in eq. 7)."""


def rot_x(t: float) -> np.ndarray:
    """Elementary rotation R_x(t)."""
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_z(t: float) -> np.ndarray:
    """Elementary rotation R_z(t)."""
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def unit(t: float) -> np.ndarray:
    """[cos t, sin t]."""
    return np.array([np.cos(t), np.sin(t)])


def _perp(t: float) -> np.ndarray:
    return np.array([-np.sin(t), np.cos(t)])


def leg_geometry(leg: str | LegGeometry) -> LegGeometry:
    """The geometry of leg ``leg`` (a name or already a geometry)."""
    return leg if isinstance(leg, LegGeometry) else PARAMS.leg(leg)


def _active(theta_active) -> np.ndarray:
    th = np.asarray(theta_active, dtype=float).reshape(-1)
    if th.shape != (3,) or not np.all(np.isfinite(th)):
        raise InputError(f"theta_active must be 3 finite angles [rad], got {theta_active!r}")
    return th


def passive_angles(theta_active, leg: str | LegGeometry) -> tuple[float, float]:
    """Passive (theta2, theta4) [rad] from the active angles, closed form eq. (5)-(9),
    memoised on (leg, theta1, theta3) (a walking step asks for the same angles many times).

    Raises ClosureFailure (an UnreachableTargetError) if the loop cannot assemble.
    """
    key = _memo_key(theta_active, leg)
    if key is None:
        return passive_angles_closed_form(theta_active, leg)
    return _passive_cached(*key)


def _memo_key(theta_active, leg: str | LegGeometry) -> tuple[float, float, str] | None:
    """(theta1, theta3, leg name) for the memo, or None (not the model's leg geometry, or
    input the closed form must check and refuse)."""
    name = leg if isinstance(leg, str) else leg.name
    if name not in ("right", "left") or (not isinstance(leg, str) and leg is not PARAMS.leg(name)):
        return None
    th = theta_active if isinstance(theta_active, np.ndarray) else np.asarray(theta_active)
    if th.size != 3 or th.dtype.kind not in "fi":
        return None
    t0, t1, t3 = th.ravel().tolist()
    if not (math.isfinite(t0) and math.isfinite(t1) and math.isfinite(t3)):
        return None
    return t1, t3, name


@lru_cache(maxsize=1024)
def _passive_cached(t1: float, t3: float, name: str) -> tuple[float, float]:
    return passive_angles_closed_form(np.array([0.0, t1, t3]), PARAMS.leg(name))


@lru_cache(maxsize=1024)
def _passive_jacobian_cached(t1: float, t3: float, name: str) -> np.ndarray:
    out = passive_jacobian_closed_form(np.array([0.0, t1, t3]), PARAMS.leg(name))
    out.setflags(write=False)
    return out


def passive_angles_closed_form(theta_active, leg: str | LegGeometry) -> tuple[float, float]:
    """:func:`passive_angles` without the memo (the closed form evaluated every call)."""
    g = leg_geometry(leg)
    th = _active(theta_active)
    t1, t3 = th[1], th[2]
    dvec = (np.array(g.a12[:2]) - np.array(g.a14[:2]) + g.a2 * unit(t1) - g.a4 * unit(t3))
    a_c, b_c = 2.0 * g.a3 * dvec[0], 2.0 * g.a3 * dvec[1]
    e_c = g.a5**2 - g.a3**2 - dvec @ dvec
    rho = np.hypot(a_c, b_c)
    if rho < 1e-12 or abs(e_c) > rho:
        gap = (abs(e_c) - rho) / (2.0 * max(g.a3, 1e-12)) if rho > 0 else np.inf
        raise ClosureFailure(g.name, float(max(gap, 0.0)), "5R loop cannot close")
    t12 = np.arctan2(b_c, a_c) - g.assembly * np.arccos(np.clip(e_c / rho, -1.0, 1.0))
    w = dvec + g.a3 * unit(t12)
    t34 = np.arctan2(w[1], w[0])
    return float(_wrap(t12 - t1)), float(_wrap(t34 - t3))


def _wrap(t: float) -> float:
    return (t + np.pi) % (2.0 * np.pi) - np.pi


def closure_jacobians(theta_active, theta_passive,
                      leg: str | LegGeometry) -> tuple[np.ndarray, np.ndarray]:
    """J_a, J_p of eq. (3): d(r_v1 - r_v2)/d[theta1, theta3] and /d[theta2, theta4] (2x2).

    Raises ClosureFailure at the parallel singularity (links a3, a5 aligned: J_p singular).
    """
    g = leg_geometry(leg)
    t1, t3 = float(theta_active[1]), float(theta_active[2])
    t12, t34 = t1 + float(theta_passive[0]), t3 + float(theta_passive[1])
    j_a = np.column_stack([g.a2 * _perp(t1) + g.a3 * _perp(t12),
                           -(g.a4 * _perp(t3) + g.a5 * _perp(t34))])
    j_p = np.column_stack([g.a3 * _perp(t12), -g.a5 * _perp(t34)])
    if abs(np.sin(t34 - t12)) < 1e-12:  # det J_p = -a3 a5 sin(th34 - th12)
        raise ClosureFailure(g.name, 0.0, "at the parallel singularity of the 5R (J_p singular)")
    return j_a, j_p


def passive_jacobian(theta_active, leg: str | LegGeometry) -> np.ndarray:
    """J_pa = -J_p^{-1} J_a, eq. (4), as a 2x3 matrix d[theta2, theta4]/d theta_active,
    memoised like :func:`passive_angles` (a fresh copy is returned).

    Column 0 (theta0) is zero; columns 1:3 are the paper's 2x2 J_pa w.r.t. [theta1, theta3].
    """
    key = _memo_key(theta_active, leg)
    if key is None:
        return passive_jacobian_closed_form(theta_active, leg)
    return _passive_jacobian_cached(*key).copy()


def passive_jacobian_closed_form(theta_active, leg: str | LegGeometry) -> np.ndarray:
    """:func:`passive_jacobian` without the memo."""
    th = _active(theta_active)
    tp = passive_angles_closed_form(th, leg)
    j_a, j_p = closure_jacobians(th, tp, leg)
    out = np.zeros((2, 3))
    out[:, 1:] = -np.linalg.solve(j_p, j_a)
    return out


def passive_bias(theta_active, theta_dot, leg: str | LegGeometry) -> np.ndarray:
    """d^2[theta2, theta4]/dt^2 at zero active acceleration [rad/s^2] (d/dt J_pa . theta_dot).

    From d^2/dt^2 (r_v1 - r_v2) = 0 with the centripetal terms of both chains.
    """
    g = leg_geometry(leg)
    th = _active(theta_active)
    tp = passive_angles(th, g)
    j_a, j_p = closure_jacobians(th, tp, g)
    w1, w3 = float(theta_dot[1]), float(theta_dot[2])
    wp = -np.linalg.solve(j_p, j_a @ np.array([w1, w3]))
    t1, t3 = th[1], th[2]
    t12, t34 = t1 + tp[0], t3 + tp[1]
    w12, w34 = w1 + wp[0], w3 + wp[1]
    cen = (-g.a2 * w1**2 * unit(t1) - g.a3 * w12**2 * unit(t12)
           + g.a4 * w3**2 * unit(t3) + g.a5 * w34**2 * unit(t34))
    return -np.linalg.solve(j_p, cen)


def foot_position(theta_active, leg: str | LegGeometry) -> np.ndarray:
    """Foot point r_c [m, F_B], eq. (10): a0 + Rx(th0)(a14 + Rz(th3) a4 + Rz(th34)(a5 + a6))."""
    g = leg_geometry(leg)
    th = _active(theta_active)
    _, t4 = passive_angles(th, g)
    t3, t34 = th[2], th[2] + t4
    p = np.array(g.a14) + np.r_[g.a4 * unit(t3) + g.a56 * unit(t34), 0.0]
    return np.array(g.a0) + rot_x(th[0]) @ p


def foot_jacobian(theta_active, leg: str | LegGeometry) -> np.ndarray:
    """d r_c / d theta_active (3x3) [m/rad, F_B], through the passive Jacobian (eq. 4, 10)."""
    g = leg_geometry(leg)
    th = _active(theta_active)
    _, t4 = passive_angles(th, g)
    t3, t34 = th[2], th[2] + t4
    jpa = passive_jacobian(th, g)
    p = np.array(g.a14) + np.r_[g.a4 * unit(t3) + g.a56 * unit(t34), 0.0]
    r0 = rot_x(th[0])
    jac = np.zeros((3, 3))
    jac[:, 0] = np.cross([1.0, 0.0, 0.0], r0 @ p)
    # in-plane derivative w.r.t. (theta3, theta34)
    d3 = np.r_[g.a4 * _perp(t3), 0.0]
    d34 = np.r_[g.a56 * _perp(t34), 0.0]
    # theta34 = theta3 + theta4(theta1, theta3)
    dt34 = np.array([0.0, jpa[1, 1], 1.0 + jpa[1, 2]])
    jac[:, 1] = r0 @ (d34 * dt34[1])
    jac[:, 2] = r0 @ (d3 + d34 * dt34[2])
    return jac


def _two_link(target: np.ndarray, l1: float, l2: float, sign: int, leg: str,
              what: str) -> tuple[float, float]:
    """Planar 2-link inverse: (base angle, relative angle) reaching ``target`` [m], eqs. (12)-(20).

    ``sign`` picks the branch of the relative angle; outside the annulus [|l1-l2|, l1+l2]
    raises UnreachableTargetError with the distance to it.
    """
    dist = float(np.hypot(*target))
    lo, hi = abs(l1 - l2), l1 + l2
    if dist > hi or dist < lo:
        raise UnreachableTargetError(leg, dist - hi if dist > hi else lo - dist, what)
    c = (dist**2 - l1**2 - l2**2) / (2.0 * l1 * l2)
    rel = sign * np.arccos(np.clip(c, -1.0, 1.0))
    base = np.arctan2(target[1], target[0]) - np.arctan2(l2 * np.sin(rel), l1 + l2 * np.cos(rel))
    return float(base), float(rel)


def inverse_kinematics(r_c, leg: str | LegGeometry, branch: Branch | None = None) -> np.ndarray:
    """Active angles [theta0, theta1, theta3] [rad] placing the foot at ``r_c`` [m, F_B].

    Eq. (11)-(20) on an explicit ``branch`` (default: the leg's declared one).  Raises
    UnreachableTargetError(leg, distance) when the target is outside the branch's workspace;
    ``distance`` is exact for the reach annulus of chain 2 and the hip cylinder, and the closure
    gap at v (a lower-bound estimate) for chain 1 and for crossing the parallel singularity.
    """
    g = leg_geometry(leg)
    br = branch or g.branch
    r = np.asarray(r_c, dtype=float).reshape(-1)
    if r.shape != (3,) or not np.all(np.isfinite(r)):
        raise InputError(f"foot target must be 3 finite coordinates [m], got {r_c!r}")
    r1 = r - np.array(g.a0)
    d = g.d
    rho2 = r1[1] ** 2 + r1[2] ** 2 - d**2
    if rho2 < 0.0:
        raise UnreachableTargetError(g.name, abs(d) - np.hypot(r1[1], r1[2]),
                                     "inside the hip cylinder")
    y_s = br.hip * np.sqrt(rho2)  # eq. (11): r_a with the hip sign
    th0 = np.arctan2(r1[2], r1[1]) - np.arctan2(d, y_s)
    # chain 2 (eq. 12-16): joint 3 -> foot, lengths a4, a56
    pc = np.array([r1[0] - g.a14[0], y_s - g.a14[1]])
    t3, t4 = _two_link(pc, g.a4, g.a56, br.knee, g.name, "outside the reach of chain 2")
    t34 = t3 + t4
    # chain 1 (eq. 17-20): v from joint 1, lengths a2, a3
    v = np.array(g.a14[:2]) + g.a4 * unit(t3) + g.a5 * unit(t34)
    rcl = v - np.array(g.a12[:2])
    t1, t2 = _two_link(rcl, g.a2, g.a3, br.elbow, g.name,
                       "closure point v outside the reach of chain 1")
    # assembly mode of the 5R must match the one passive_angles uses
    cross = float(np.sin(t34 - (t1 + t2)))  # cross(u12, u34)_z
    if np.sign(cross) != g.assembly:
        raise UnreachableTargetError(g.name, abs(cross) * min(g.a3, g.a5),
                                     "beyond the parallel singularity of the 5R")
    return np.array([_wrap(th0), _wrap(t1), _wrap(t3)])


def leg_branch_of(theta_active, leg: str | LegGeometry) -> Branch:
    """Branch signs (knee, elbow, hip) realised by a configuration."""
    g = leg_geometry(leg)
    th = _active(theta_active)
    t2, t4 = passive_angles(th, g)
    p = np.array(g.a14[:2]) + g.a4 * unit(th[2]) + g.a56 * unit(th[2] + t4)
    return Branch(knee=int(np.sign(t4)), elbow=int(np.sign(t2)), hip=int(np.sign(p[1])))


def _base_vector(base_pose) -> np.ndarray:
    import pinocchio as pin

    if isinstance(base_pose, pin.SE3):
        return pin.SE3ToXYZQUAT(base_pose)
    b = np.asarray(base_pose, dtype=float).reshape(-1)
    if b.shape != (7,) or not np.all(np.isfinite(b)):
        raise InputError("base_pose must be a pinocchio.SE3 or [x, y, z, qx, qy, qz, qw]")
    n = np.linalg.norm(b[3:])
    if abs(n - 1.0) > 1e-6:
        raise InputError(f"base quaternion must have unit norm, got {n:.6g}")
    return b


def tree_configuration(base_pose, theta_right, theta_left, model=None) -> np.ndarray:
    """Full Pinocchio configuration of urdf/aslb.urdf (free-flyer root), passive joints filled.

    ``base_pose``: pinocchio.SE3 of F_B in the world or [x, y, z, qx, qy, qz, qw];
    ``theta_right``/``theta_left``: active [theta0, theta1, theta3] [rad].  ``model`` defaults to
    :func:`aslb_coop.robots.aslb.urdf.tree_model`.
    """
    if model is None:
        model = tree_model()
    q = np.zeros(model.nq)
    q[:7] = _base_vector(base_pose)
    for leg, th in (("right", theta_right), ("left", theta_left)):
        ta = _active(th)
        tp = passive_angles(ta, leg)
        full = (ta[0], ta[1], tp[0], ta[2], tp[1])
        for k, val in enumerate(full):
            q[model.joints[model.getJointId(f"{leg}_theta{k}")].idx_q] = val
    return q
