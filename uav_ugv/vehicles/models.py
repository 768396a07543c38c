"""Quadcopter (60) and rover (61) dynamics, in numpy (simulation) and CasADi (MPC).

Conventions (as the paper): world NED, z DOWN; body FRD.
* Quad state x_q (12) = [p (3) [m], v (3) [m/s] inertial, e = (roll, pitch, yaw) [rad] of the
  z-y-x sequence C = Rz(yaw) Ry(pitch) Rx(roll) (body -> world), w (3) [rad/s] body rates];
  input u_q = [f [N] total thrust along -u3, t (3) [N m] body torques].
  p' = v, v' = g u3 - (f / m) C u3 + F_ext / m, e' = E(e)^-1 w, w' = J^-1 (t - w x J w).
* Rover state x_r (5) = [px, py [m], psi [rad], vx [m/s] body forward speed, wz [rad/s]];
  input u_r = [f_right, f_left] [N] traction forces at body y = +b/2 and -b/2.
  px' = vx cos psi, py' = vx sin psi, psi' = wz, vx' = (f_r + f_l) / m_r,
  wz' = (b / 2) (f_l - f_r) / J_r  (z down: the right track pushing harder turns LEFT, wz < 0).
  The rover is non-holonomic: the wheels supply the lateral force m_r vx wz that keeps the body's
  lateral speed zero (``rover_lateral_force``); the tests apply it to Pinocchio's planar model.
The CasADi expressions are Pinocchio's ABA of the two URDFs on ``casadi::SX``, from the toolkit's
compiled Pinocchio (``coop_common.pinocchio_casadi``); tests/uav_ugv/test_models.py proves them
equal to the closed forms above and to the hand-written CasADi models kept there as reference.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from uav_ugv.vehicles.params import URDF_DIR, QuadParams, RoverParams

NXQ, NUQ, NXR, NUR = 12, 4, 5, 2


def rot_zyx(e: np.ndarray) -> np.ndarray:
    """C = Rz(yaw) Ry(pitch) Rx(roll), body -> world, for e = (roll, pitch, yaw) [rad]."""
    cr, sr = np.cos(e[0]), np.sin(e[0])
    cp, sp = np.cos(e[1]), np.sin(e[1])
    cy, sy = np.cos(e[2]), np.sin(e[2])
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b over the last axis (broadcast): ``np.cross``'s arithmetic, without its overhead
    (it dominated the contact simulation)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    c0 = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out = np.empty(np.shape(c0) + (3,))
    out[..., 0] = c0
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def euler_rate_map_inv(e: np.ndarray) -> np.ndarray:
    """E(e)^-1 with w = E(e) e' for the z-y-x sequence (singular at pitch = +-pi/2)."""
    cr, sr = np.cos(e[0]), np.sin(e[0])
    cp, tp = np.cos(e[1]), np.tan(e[1])
    return np.array([[1.0, sr * tp, cr * tp], [0.0, cr, -sr], [0.0, sr / cp, cr / cp]])


def quad_dynamics(x: np.ndarray, u: np.ndarray, qp: QuadParams,
                  f_ext: np.ndarray | None = None) -> np.ndarray:
    """x_q' of eq. (60) [SI]; ``f_ext`` an extra inertial force on the CoM [N] (e.g. wind)."""
    e, w = x[6:9], x[9:12]
    c = rot_zyx(e)
    acc = np.array([0.0, 0.0, qp.g]) - (u[0] / qp.mass) * c[:, 2]
    if f_ext is not None:
        acc = acc + np.asarray(f_ext) / qp.mass
    j = qp.inertia
    wdot = np.linalg.solve(j, u[1:4] - cross(w, j @ w))
    return np.concatenate([x[3:6], acc, euler_rate_map_inv(e) @ w, wdot])


def rover_dynamics(x: np.ndarray, u: np.ndarray, rp: RoverParams) -> np.ndarray:
    """x_r' of eq. (61) [SI] (z down, right wheels at +b/2)."""
    psi, vx, wz = x[2], x[3], x[4]
    return np.array([vx * np.cos(psi), vx * np.sin(psi), wz, (u[0] + u[1]) / rp.mass,
                     0.5 * rp.track_width * (u[1] - u[0]) / rp.j_z])


def rover_lateral_force(x: np.ndarray, rp: RoverParams) -> float:
    """Lateral (body y) wheel force [N] that enforces zero side slip: m_r vx wz."""
    return float(rp.mass * x[3] * x[4])


def rk4(f, x: np.ndarray, u: np.ndarray, dt: float, *args, substeps: int = 1) -> np.ndarray:
    """Classic Runge-Kutta 4 of x' = f(x, u, *args) over ``dt`` [s] with zero-order-hold u."""
    h = dt / substeps
    for _ in range(substeps):
        k1 = f(x, u, *args)
        k2 = f(x + 0.5 * h * k1, u, *args)
        k3 = f(x + 0.5 * h * k2, u, *args)
        k4 = f(x + h * k3, u, *args)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


# ----------------------------------------------------------------------------- CasADi
def _ca_rot_zyx(e: ca.SX) -> ca.SX:
    cr, sr, cp, sp = ca.cos(e[0]), ca.sin(e[0]), ca.cos(e[1]), ca.sin(e[1])
    cy, sy = ca.cos(e[2]), ca.sin(e[2])
    return ca.vertcat(
        ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
        ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
        ca.horzcat(-sp, cp * sr, cp * cr),
    )


def _ca_quat_zyx(e: ca.SX) -> ca.SX:
    """Unit quaternion ``[x, y, z, w]`` of C = Rz(yaw) Ry(pitch) Rx(roll) (Pinocchio's order)."""
    cr, sr = ca.cos(e[0] / 2), ca.sin(e[0] / 2)
    cp, sp = ca.cos(e[1] / 2), ca.sin(e[1] / 2)
    cy, sy = ca.cos(e[2] / 2), ca.sin(e[2] / 2)
    return ca.vertcat(sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
                      cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


@lru_cache(maxsize=8)
def _urdf_aba(urdf: str, joint: str, inertia: tuple, gravity: tuple) -> ca.Function:
    """``aba(q, v, tau)`` of the URDF's base link on a ``joint`` root ("free_flyer" or "planar"),
    its inertial replaced by ``inertia = (mass, com, I)``, through the compiled Pinocchio."""
    import pinocchio as pin

    from coop_common.pinocchio_casadi import aba_function

    root = pin.JointModelFreeFlyer() if joint == "free_flyer" else pin.JointModelPlanar()
    model = pin.buildModelFromUrdf(urdf, root)
    mass, com, rot = inertia
    model.inertias[1] = pin.Inertia(mass, np.array(com), np.array(rot).reshape(3, 3))
    model.gravity.linear = np.array(gravity)
    return aba_function(model)


def quad_aba(qp: QuadParams) -> ca.Function:
    """Pinocchio's ABA (SX) of ``urdf/quadcopter.urdf`` on a free flyer, world NED (gravity
    ``[0, 0, g]``), with ``qp``'s mass and inertia: ``(q [7], v [6] LOCAL, tau [6]) -> a``."""
    return _urdf_aba(str(URDF_DIR / "quadcopter.urdf"), "free_flyer",
                     (qp.mass, tuple(qp.com), tuple(np.ravel(qp.inertia))), (0.0, 0.0, qp.g))


def rover_aba(rp: RoverParams) -> ca.Function:
    """Pinocchio's ABA (SX) of ``urdf/rover.urdf`` on a planar joint, with ``rp``'s mass and
    yaw inertia: ``(q [x, y, cos, sin], v [vx, vy, wz] LOCAL, tau [3]) -> a``."""
    from uav_ugv.vehicles.params import read_inertial

    ine = read_inertial(URDF_DIR / "rover.urdf")
    rot = np.array(ine.inertia, float)
    rot[2, 2] = rp.j_z
    return _urdf_aba(str(URDF_DIR / "rover.urdf"), "planar",
                     (rp.mass, tuple(ine.com), tuple(rot.ravel())), (0.0, 0.0, 0.0))


def quad_casadi(qp: QuadParams) -> ca.Function:
    """CasADi SX function ``f_quad(x[12], u[4], f_ext[3]) -> x'[12]`` of eq. (60).

    Pinocchio's ABA of ``urdf/quadcopter.urdf`` (:func:`quad_aba`, compiled): the thrust
    ``-f u3``, the torques ``t`` and the world force ``f_ext`` rotated into the body frame are
    the free flyer's generalized force (CoM at the origin); the LOCAL spatial acceleration
    becomes the inertial one, ``v' = C (a + w x C^T v)``.
    """
    if np.linalg.norm(qp.com) > 0:
        raise ValueError("quad model assumes the CoM at the body origin")
    x, u, fe = ca.SX.sym("x", NXQ), ca.SX.sym("u", NUQ), ca.SX.sym("f_ext", 3)
    e, w = x[6:9], x[9:12]
    c = _ca_rot_zyx(e)
    v_body = ca.mtimes(c.T, x[3:6])
    tau = ca.vertcat(ca.mtimes(c.T, fe) - ca.vertcat(0, 0, u[0]), u[1:4])
    a = quad_aba(qp)(ca.vertcat(x[0:3], _ca_quat_zyx(e)), ca.vertcat(v_body, w), tau)
    acc = ca.mtimes(c, a[0:3] + ca.cross(w, v_body))
    cr, sr, cp, tp = ca.cos(e[0]), ca.sin(e[0]), ca.cos(e[1]), ca.tan(e[1])
    einv = ca.vertcat(ca.horzcat(1, sr * tp, cr * tp), ca.horzcat(0, cr, -sr),
                      ca.horzcat(0, sr / cp, cr / cp))
    xdot = ca.vertcat(x[3:6], acc, ca.mtimes(einv, w), a[3:6])
    return ca.Function("f_quad", [x, u, fe], [xdot], ["x", "u", "f_ext"], ["xdot"],
                       {"cse": True})


def rover_casadi(rp: RoverParams) -> ca.Function:
    """CasADi SX function ``f_rover(x[5], u[2]) -> x'[5]`` of eq. (61).

    Pinocchio's ABA of ``urdf/rover.urdf`` on a planar joint (:func:`rover_aba`, compiled),
    driven by the tracks' force and yaw torque and the wheels' no-slip lateral force
    (``rover_lateral_force``), at zero side slip.
    """
    x, u = ca.SX.sym("x", NXR), ca.SX.sym("u", NUR)
    tau = ca.vertcat(u[0] + u[1], rp.mass * x[3] * x[4], 0.5 * rp.track_width * (u[1] - u[0]))
    q = ca.vertcat(x[0], x[1], ca.cos(x[2]), ca.sin(x[2]))
    a = rover_aba(rp)(q, ca.vertcat(x[3], 0, x[4]), tau)
    xdot = ca.vertcat(x[3] * ca.cos(x[2]), x[3] * ca.sin(x[2]), x[4], a[0], a[2])
    return ca.Function("f_rover", [x, u], [xdot], ["x", "u"], ["xdot"], {"cse": True})


def quad_jacobians(qp: QuadParams) -> ca.Function:
    """``jac(x, u) -> (f, df/dx, df/du)`` of eq. (60) without external force (for the LMPC)."""
    f = quad_casadi(qp)
    x, u = ca.SX.sym("x", NXQ), ca.SX.sym("u", NUQ)
    xd = f(x, u, ca.DM.zeros(3))
    return ca.Function("quad_jac", [x, u], [xd, ca.jacobian(xd, x), ca.jacobian(xd, u)])


def quad_linearization(x: np.ndarray, u: np.ndarray, qp: QuadParams):
    """(f, df/dx, df/du) of eq. (60) in closed form (numpy; checked against CasADi in tests)."""
    r, p, y = x[6:9]
    w = x[9:12]
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    tp = sp / cp
    c3 = np.array([cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr])  # C u3
    dc3 = np.array([  # columns: d(C u3)/d roll, pitch, yaw
        [-cy * sp * sr + sy * cr, cy * cp * cr, -sy * sp * cr + cy * sr],
        [-sy * sp * sr - cy * cr, sy * cp * cr, cy * sp * cr + sy * sr],
        [-cp * sr, -sp * cr, 0.0],
    ])
    einv = np.array([[1.0, sr * tp, cr * tp], [0.0, cr, -sr], [0.0, sr / cp, cr / cp]])
    sec2 = 1.0 / (cp * cp)
    de_dr = np.array([[0.0, cr * tp, -sr * tp], [0.0, -sr, -cr], [0.0, cr / cp, -sr / cp]]) @ w
    de_dp = np.array([[0.0, sr * sec2, cr * sec2], [0.0, 0.0, 0.0],
                      [0.0, sr * tp / cp, cr * tp / cp]]) @ w
    j = qp.inertia
    jinv = np.linalg.inv(j)
    jw = j @ w
    wdot = jinv @ (u[1:4] - cross(w, jw))

    def skew(v):
        return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])

    f = np.concatenate([x[3:6], np.array([0.0, 0.0, qp.g]) - (u[0] / qp.mass) * c3,
                        einv @ w, wdot])
    a = np.zeros((NXQ, NXQ))
    a[0:3, 3:6] = np.eye(3)
    a[3:6, 6:9] = -(u[0] / qp.mass) * dc3
    a[6:9, 6] = de_dr
    a[6:9, 7] = de_dp
    a[6:9, 9:12] = einv
    a[9:12, 9:12] = -jinv @ (skew(w) @ j - skew(jw))
    b = np.zeros((NXQ, NUQ))
    b[3:6, 0] = -c3 / qp.mass
    b[9:12, 1:4] = jinv
    return f, a, b
