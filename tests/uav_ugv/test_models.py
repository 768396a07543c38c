"""Quadcopter (60) and rover (61) models against Pinocchio's ABA of urdf/quadcopter.urdf and
urdf/rover.urdf under the same applied wrench, and the Euler-rate map against the rotation.

The NMPC's CasADi models are the compiled Pinocchio's ABA of the URDFs; the hand-written CasADi
forms of eq. (60)-(61) are kept here only as their reference."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from uav_ugv.vehicles import models
from uav_ugv.vehicles.params import URDF_DIR, QuadParams, RoverParams

QP = QuadParams.from_urdf()
RP = RoverParams.from_urdf()


def _ref_quad_casadi(qp: QuadParams) -> ca.Function:
    """The hand-written eq. (60) (Newton-Euler of one body, CoM at the origin)."""
    x, u, fe = ca.SX.sym("x", 12), ca.SX.sym("u", 4), ca.SX.sym("f_ext", 3)
    e, w = x[6:9], x[9:12]
    cr, sr, cp, sp = ca.cos(e[0]), ca.sin(e[0]), ca.cos(e[1]), ca.sin(e[1])
    cy, sy = ca.cos(e[2]), ca.sin(e[2])
    c = ca.vertcat(ca.horzcat(cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr),
                   ca.horzcat(sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr),
                   ca.horzcat(-sp, cp * sr, cp * cr))
    acc = ca.vertcat(0, 0, qp.g) - (u[0] / qp.mass) * c[:, 2] + fe / qp.mass
    j = ca.DM(qp.inertia)
    wdot = ca.solve(j, u[1:4] - ca.cross(w, ca.mtimes(j, w)))
    tp = ca.tan(e[1])
    einv = ca.vertcat(ca.horzcat(1, sr * tp, cr * tp), ca.horzcat(0, cr, -sr),
                      ca.horzcat(0, sr / cp, cr / cp))
    return ca.Function("ref", [x, u, fe], [ca.vertcat(x[3:6], acc, ca.mtimes(einv, w), wdot)])


def _ref_rover_casadi(rp: RoverParams) -> ca.Function:
    """The hand-written eq. (61)."""
    x, u = ca.SX.sym("x", 5), ca.SX.sym("u", 2)
    xdot = ca.vertcat(x[3] * ca.cos(x[2]), x[3] * ca.sin(x[2]), x[4], (u[0] + u[1]) / rp.mass,
                      0.5 * rp.track_width * (u[1] - u[0]) / rp.j_z)
    return ca.Function("ref", [x, u], [xdot])


@pytest.mark.parametrize("seed", range(3))
def test_urdf_models_equal_the_hand_written_ones(seed):
    """Pinocchio's ABA of the URDFs (the NMPC's models) equals eq. (60)-(61) written by hand,
    also for parameters other than the URDF's (they replace its inertial)."""
    rng = np.random.default_rng(40 + seed)
    heavy = QuadParams(mass=1.1, inertia=np.diag([0.013, 0.012, 0.03]))
    for qp in (QP, heavy):
        x = rng.normal(size=12)
        x[6:9] = rng.uniform(-1.0, 1.0, 3)
        u, fe = np.array([rng.uniform(0, 12), *rng.normal(scale=0.3, size=3)]), rng.normal(size=3)
        np.testing.assert_allclose(np.array(models.quad_casadi(qp)(x, u, fe)).ravel(),
                                   np.array(_ref_quad_casadi(qp)(x, u, fe)).ravel(), atol=1e-12)
    for rp in (RP, RoverParams(mass=1.3, j_z=0.2)):
        x, u = rng.normal(size=5), rng.normal(size=2)
        np.testing.assert_allclose(np.array(models.rover_casadi(rp)(x, u)).ravel(),
                                   np.array(_ref_rover_casadi(rp)(x, u)).ravel(), atol=1e-12)


def _quad_model() -> pin.Model:
    m = pin.buildModelFromUrdf(str(URDF_DIR / "quadcopter.urdf"), pin.JointModelFreeFlyer())
    m.gravity.linear = np.array([0.0, 0.0, QP.g])  # Pinocchio world = NED (z down)
    return m


def test_params_from_urdf():
    assert QP.mass == pytest.approx(1.0) and QP.hover_thrust < QP.f_max
    assert RP.mass == 1.0 and RP.j_z == 0.1 and RP.track_width == pytest.approx(0.30)
    assert RP.dock_height == pytest.approx(0.10)


def test_cross_is_numpys_bit_for_bit():
    """The simulation's cross product broadcasts like ``np.cross`` and rounds like it (the
    contact simulation's results do not move with it)."""
    rng = np.random.default_rng(3)
    for sa, sb in [((3,), (3,)), ((4, 3), (4, 3)), ((3,), (4, 3)), ((4, 3), (3,))]:
        a = rng.normal(size=sa) * 10.0 ** rng.uniform(-6, 6, size=sa)
        b = rng.normal(size=sb)
        assert np.array_equal(models.cross(a, b), np.cross(a, b))
    np.testing.assert_allclose(models.cross(np.eye(3)[0], np.eye(3)[1]), np.eye(3)[2])


@pytest.mark.parametrize("seed", range(5))
def test_quad_matches_pinocchio_aba(seed):
    rng = np.random.default_rng(seed)
    model = _quad_model()
    data = model.createData()
    x = rng.normal(size=12)
    x[6:9] = rng.uniform(-1.0, 1.0, 3)
    u = np.array([rng.uniform(0, 12), *rng.normal(scale=0.3, size=3)])
    f_ext = rng.normal(size=3)
    c = models.rot_zyx(x[6:9])
    quat = pin.Quaternion(c)
    q = np.concatenate([x[:3], quat.coeffs()])
    v_body = c.T @ x[3:6]
    v = np.concatenate([v_body, x[9:12]])
    # thrust -f u3 and torques t in the body frame, wind force in the world frame -> body
    wrench = pin.Force(np.array([0, 0, -u[0]]) + c.T @ f_ext, u[1:4])
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    fext[1] = wrench
    a = pin.aba(model, data, q, v, np.zeros(6), fext)
    acc_world = c @ (a[:3] + np.cross(x[9:12], v_body))  # classical acceleration of the CoM
    xd_np = models.quad_dynamics(x, u, QP, f_ext)
    xd_ca = np.array(models.quad_casadi(QP)(x, u, f_ext)).ravel()
    np.testing.assert_allclose(xd_ca, xd_np, atol=1e-12)
    np.testing.assert_allclose(xd_ca[3:6], acc_world, atol=1e-9)
    np.testing.assert_allclose(xd_ca[9:12], a[3:6], atol=1e-9)
    np.testing.assert_allclose(xd_ca[0:3], x[3:6], atol=1e-12)


def test_euler_rate_map_matches_rotation():
    rng = np.random.default_rng(7)
    for _ in range(5):
        e = rng.uniform(-1.0, 1.0, 3)
        w = rng.normal(size=3)
        edot = models.euler_rate_map_inv(e) @ w
        h = 1e-6
        dc = (models.rot_zyx(e + h * edot) - models.rot_zyx(e - h * edot)) / (2 * h)
        np.testing.assert_allclose(dc, models.rot_zyx(e) @ pin.skew(w), atol=1e-7)
        np.testing.assert_allclose(models.rot_zyx(e), pin.rpy.rpyToMatrix(e), atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_rover_matches_pinocchio_aba(seed):
    rng = np.random.default_rng(100 + seed)
    model = pin.buildModelFromUrdf(str(URDF_DIR / "rover.urdf"), pin.JointModelPlanar())
    data = model.createData()
    x = np.array([*rng.normal(size=2), rng.uniform(-3, 3), rng.normal(), rng.normal()])
    u = rng.normal(size=2)
    q = np.array([x[0], x[1], np.cos(x[2]), np.sin(x[2])])
    v = np.array([x[3], 0.0, x[4]])  # no side slip
    # traction at the contact frames (URDF) + the no-slip lateral force of the wheels
    pin.framesForwardKinematics(model, data, q)
    r_right = model.frames[model.getFrameId("right_contact")].placement.translation
    r_left = model.frames[model.getFrameId("left_contact")].placement.translation
    f_r = np.array([u[0], 0, 0])
    f_l = np.array([u[1], 0, 0])
    f_lat = np.array([0, models.rover_lateral_force(x, RP), 0])
    force = f_r + f_l + f_lat
    torque = np.cross(r_right, f_r) + np.cross(r_left, f_l)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    fext[1] = pin.Force(force, torque)
    a = pin.aba(model, data, q, v, np.zeros(3), fext)
    xd = np.array(models.rover_casadi(RP)(x, u)).ravel()
    np.testing.assert_allclose(xd, models.rover_dynamics(x, u, RP), atol=1e-12)
    np.testing.assert_allclose(xd[3], a[0], atol=1e-9)  # forward acceleration
    np.testing.assert_allclose(a[1], 0.0, atol=1e-9)  # lateral speed stays zero
    np.testing.assert_allclose(xd[4], a[2], atol=1e-9)  # yaw acceleration
    c, s = np.cos(x[2]), np.sin(x[2])
    np.testing.assert_allclose(xd[:2], [c * v[0], s * v[0]], atol=1e-12)


def test_rk4_hover_is_equilibrium():
    x = np.zeros(12)
    x[8] = 0.7
    u = np.array([QP.hover_thrust, 0, 0, 0])
    np.testing.assert_allclose(models.rk4(models.quad_dynamics, x, u, 0.05, QP), x, atol=1e-12)


def test_jacobians_match_finite_differences():
    jac = models.quad_jacobians(QP)
    rng = np.random.default_rng(3)
    x, u = rng.normal(scale=0.3, size=12), np.array([9.0, 0.1, -0.1, 0.02])
    _, a, b = (np.array(m) for m in jac(x, u))
    h = 1e-6
    for k in range(12):
        dx = np.zeros(12)
        dx[k] = h
        fd = (models.quad_dynamics(x + dx, u, QP) - models.quad_dynamics(x - dx, u, QP)) / (2 * h)
        np.testing.assert_allclose(a[:, k], fd, atol=1e-6)
    for k in range(4):
        du = np.zeros(4)
        du[k] = h
        fd = (models.quad_dynamics(x, u + du, QP) - models.quad_dynamics(x, u - du, QP)) / (2 * h)
        np.testing.assert_allclose(b[:, k], fd, atol=1e-6)


def test_closed_form_linearization_matches_casadi():
    jac = models.quad_jacobians(QP)
    rng = np.random.default_rng(11)
    for _ in range(5):
        x = rng.normal(scale=0.5, size=12)
        u = np.array([rng.uniform(0, 12), *rng.normal(scale=0.2, size=3)])
        f, a, b = models.quad_linearization(x, u, QP)
        fc, ac, bc = (np.array(m) for m in jac(x, u))
        np.testing.assert_allclose(f, fc.ravel(), atol=1e-12)
        np.testing.assert_allclose(a, ac, atol=1e-12)
        np.testing.assert_allclose(b, bc, atol=1e-12)
