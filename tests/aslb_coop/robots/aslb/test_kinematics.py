"""ASLB 5R leg kinematics against Pinocchio placements, finite differences and closed forms."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.errors import InputError, UnreachableTargetError
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.closed_loop import tree_model
from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS, PARAMS, Branch, nominal_base_placement


def _sample_branch_configs(leg: str, rng: np.random.Generator, n: int) -> np.ndarray:
    """Active angles near the nominal stance that realise the leg's declared branch/assembly."""
    nominal = kin.inverse_kinematics(INITIAL_FEET[leg], leg)
    out = []
    g = PARAMS.leg(leg)
    while len(out) < n:
        th = nominal + rng.uniform(-0.5, 0.5, 3)
        try:
            br = kin.leg_branch_of(th, leg)
        except UnreachableTargetError:
            continue
        if br == g.branch:
            out.append(th)
    return np.array(out)


@pytest.mark.parametrize("leg", LEGS)
def test_fk_of_ik_is_identity_over_workspace_box(leg, rng):
    """>= 1000 targets in a box around the initial foot: all reachable, FK(IK(r)) = r."""
    r0 = INITIAL_FEET[leg]
    targets = r0 + rng.uniform([-0.06, -0.04, -0.04], [0.06, 0.04, 0.04], size=(1000, 3))
    worst = 0.0
    for r in targets:
        th = kin.inverse_kinematics(r, leg)
        assert kin.leg_branch_of(th, leg) == PARAMS.leg(leg).branch
        worst = max(worst, np.max(np.abs(kin.foot_position(th, leg) - r)))
    assert worst <= 1e-9


@pytest.mark.parametrize("leg", LEGS)
def test_ik_inverts_fk_on_chosen_branch(leg, rng):
    ths = _sample_branch_configs(leg, rng, 1000)
    err = max(np.max(np.abs(kin.inverse_kinematics(kin.foot_position(th, leg), leg) - th))
              for th in ths)
    assert err <= 1e-9


@pytest.mark.parametrize("leg", LEGS)
def test_other_branches_reach_the_same_foot(leg):
    r = INITIAL_FEET[leg]
    base = PARAMS.leg(leg)
    sols = []
    for knee, elbow in ((1, -1), (1, 1), (-1, -1), (-1, 1)):
        for assembly in (1, -1):
            g = dataclasses.replace(base, assembly=assembly)
            try:
                th = kin.inverse_kinematics(r, g, Branch(knee, elbow, -1))
            except UnreachableTargetError:
                continue
            np.testing.assert_allclose(kin.foot_position(th, g), r, atol=1e-12)
            assert kin.leg_branch_of(th, g) == Branch(knee, elbow, -1)
            sols.append(th)
    assert len(sols) >= 4  # several genuinely different solutions


@pytest.mark.parametrize("leg", LEGS)
def test_initial_feet_well_inside_workspace(leg, rng):
    """Every point within 4 cm of the Sec. 6 initial foot is reachable on the nominal branch."""
    r0 = INITIAL_FEET[leg]
    dirs = rng.standard_normal((300, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    for d in dirs:
        kin.inverse_kinematics(r0 + 0.04 * d, leg)
    th = kin.inverse_kinematics(r0, leg)
    assert np.all(np.abs(th) < np.pi - 0.3)
    assert abs(th[0]) < PARAMS.theta0_limit - 0.5


def test_closure_and_foot_against_pinocchio_placements(rng):
    model = tree_model()
    data = model.createData()
    base = pin.SE3.Random()
    for _ in range(50):
        ths = {leg: _sample_branch_configs(leg, rng, 1)[0] for leg in LEGS}
        q = kin.tree_configuration(base, ths["right"], ths["left"], model)
        pin.framesForwardKinematics(model, data, q)
        o_b = data.oMf[model.getFrameId("base_link")]
        for leg in LEGS:
            v1 = data.oMf[model.getFrameId(f"{leg}_v1")].translation
            v2 = data.oMf[model.getFrameId(f"{leg}_v2")].translation
            assert np.linalg.norm(v1 - v2) <= 1e-10
            foot = o_b.actInv(data.oMf[model.getFrameId(f"{leg}_foot")].translation)
            np.testing.assert_allclose(foot, kin.foot_position(ths[leg], leg), atol=1e-10)


def test_nominal_placement_puts_feet_on_the_ground():
    model = tree_model()
    data = model.createData()
    q = kin.tree_configuration(nominal_base_placement(),
                               kin.inverse_kinematics(INITIAL_FEET["right"], "right"),
                               kin.inverse_kinematics(INITIAL_FEET["left"], "left"), model)
    pin.framesForwardKinematics(model, data, q)
    for leg in LEGS:
        p = data.oMf[model.getFrameId(f"{leg}_foot")].translation
        assert abs(p[2]) < 1e-12
    # right foot has the larger body z = the smaller world y (body z -> world -y)
    yr = data.oMf[model.getFrameId("right_foot")].translation[1]
    yl = data.oMf[model.getFrameId("left_foot")].translation[1]
    assert yr < yl


@pytest.mark.parametrize("leg", LEGS)
def test_passive_jacobian_and_foot_jacobian_vs_finite_differences(leg, rng):
    h = 1e-6
    for th in _sample_branch_configs(leg, rng, 20):
        jpa = kin.passive_jacobian(th, leg)
        jf = kin.foot_jacobian(th, leg)
        fd_p = np.zeros((2, 3))
        fd_f = np.zeros((3, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            fd_p[:, k] = (np.array(kin.passive_angles(th + e, leg))
                          - np.array(kin.passive_angles(th - e, leg))) / (2 * h)
            fd_f[:, k] = (kin.foot_position(th + e, leg) - kin.foot_position(th - e, leg)) / (2 * h)
        np.testing.assert_allclose(jpa, fd_p, atol=1e-7)
        np.testing.assert_allclose(jf, fd_f, atol=1e-7)
        assert np.all(jpa[:, 0] == 0.0)


@pytest.mark.parametrize("leg", LEGS)
def test_passive_bias_is_second_derivative(leg, rng):
    h = 1e-4
    for th in _sample_branch_configs(leg, rng, 10):
        w = rng.standard_normal(3)

        def tp(t, th=th, w=w):
            return np.array(kin.passive_angles(th + t * w, leg))

        fd = (tp(h) - 2 * tp(0.0) + tp(-h)) / h**2
        np.testing.assert_allclose(kin.passive_bias(th, w, leg), fd, atol=1e-5)


def test_half_angle_quadratic_of_eq8(rng):
    """tan(th12/2) from passive_angles solves (E + A) T^2 - 2 B T + (E - A) = 0 (eq. 8)."""
    g = PARAMS.right
    for th in _sample_branch_configs("right", rng, 50):
        t2, _ = kin.passive_angles(th, "right")
        u = lambda t: np.array([np.cos(t), np.sin(t)])  # noqa: E731
        d = np.array(g.a12[:2]) - np.array(g.a14[:2]) + g.a2 * u(th[1]) - g.a4 * u(th[2])
        a_c, b_c, e_c = 2 * g.a3 * d[0], 2 * g.a3 * d[1], g.a5**2 - g.a3**2 - d @ d
        t12 = np.tan(0.5 * (th[1] + t2))
        assert abs((e_c + a_c) * t12**2 - 2 * b_c * t12 + (e_c - a_c)) <= 1e-9 * (1 + t12**2)


@pytest.mark.parametrize("leg", LEGS)
def test_unreachable_targets_raise_with_leg_and_distance(leg):
    g = PARAMS.leg(leg)
    th0 = kin.inverse_kinematics(INITIAL_FEET[leg], leg)
    # straight down in the leg plane, 5 cm beyond full extension of chain 2
    reach = g.a4 + g.a56
    p = np.array([g.a14[0], g.a14[1] - reach - 0.05, g.d])
    target = np.array(g.a0) + kin.rot_x(th0[0]) @ p
    with pytest.raises(UnreachableTargetError) as exc:
        kin.inverse_kinematics(target, leg)
    assert exc.value.leg == leg
    assert exc.value.distance == pytest.approx(0.05, abs=1e-12)
    assert leg in str(exc.value)
    # far away, and inside the hip cylinder
    for bad in (np.array([2.0, 0.0, 0.0]), np.array(g.a0)):
        with pytest.raises(UnreachableTargetError) as exc:
            kin.inverse_kinematics(bad, leg)
        assert exc.value.distance > 0 and np.isfinite(exc.value.distance)
    with pytest.raises(InputError):
        kin.inverse_kinematics([np.nan, 0.0, 0.0], leg)


def test_loop_that_cannot_close_raises_no_nan():
    """Active angles whose elbows are closer than |a3 - a5|: the 5R cannot assemble."""
    g = PARAMS.right
    grid = np.linspace(-np.pi, np.pi, 73)
    bad = None
    for t1 in grid:
        for t3 in grid:
            e1 = np.array(g.a12[:2]) + g.a2 * np.array([np.cos(t1), np.sin(t1)])
            e3 = np.array(g.a14[:2]) + g.a4 * np.array([np.cos(t3), np.sin(t3)])
            if np.linalg.norm(e1 - e3) < abs(g.a3 - g.a5) - 0.01:
                bad = (t1, t3)
    assert bad is not None
    with pytest.raises(UnreachableTargetError) as exc:
        kin.passive_angles([0.0, *bad], "right")
    assert np.isfinite(exc.value.distance) and exc.value.distance > 0
    with pytest.raises(UnreachableTargetError):
        kin.foot_position([0.0, *bad], "right")
    with pytest.raises(InputError):
        kin.foot_position([0.0, np.inf, 0.0], "left")


def test_committed_urdf_matches_parameters():
    from aslb_coop.robots.aslb.urdf import URDF_PATH, urdf_xml

    assert URDF_PATH.read_text() == urdf_xml()


def test_every_link_inertia_is_physical():
    model = tree_model()
    for k in range(1, model.njoints):
        inertia = model.inertias[k]
        assert inertia.mass > 0
        ev = np.linalg.eigvalsh(inertia.inertia)
        assert ev.min() > 0
        assert ev[0] + ev[1] >= ev[2] - 1e-15  # triangle inequality of principal moments
    assert pin.computeTotalMass(model) == pytest.approx(PARAMS.total_mass, abs=1e-12)


def test_parallel_singularity_raises_instead_of_nan():
    g = PARAMS.right
    th = np.array([0.0, -0.5, -2.0])
    with pytest.raises(UnreachableTargetError):
        kin.closure_jacobians(th, (0.3, np.pi + (th[1] + 0.3) - th[2]), g)  # u34 = -u12
