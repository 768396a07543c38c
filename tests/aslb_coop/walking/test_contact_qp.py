"""Contact-phase QP (eq. 33-36): constraints on the paper's case, continuity, the Nn search."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.contact_qp import build_contact_qp, plan_contact
from aslb_coop.walking.lipm import a_discrete, rollout


def _paper_case():
    cfg = WalkConfig.paper()
    com = cfg.com
    r2 = np.asarray(cfg.r2_0)
    x0 = np.r_[(r2 - com)[[0, 2]], 0.0, 0.0]
    return cfg, x0


def test_paper_case_constraints_and_continuity():
    cfg, x0 = _paper_case()
    plan = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]))
    assert not isinstance(plan, tuple)
    assert cfg.Nn_min <= plan.Nn <= cfg.Nn
    assert plan.horizons == [plan.Nn] + [cfg.Nn] * (cfg.Np - 1)  # later phases nominal
    assert plan.legs == [2, 3, 2, 3]
    np.testing.assert_allclose(plan.phases[0][0, 0:2], x0[0:2], atol=1e-8)
    ad = a_discrete(cfg.omega0, cfg.dt)
    for p, ph in enumerate(plan.phases):
        # Euler dynamics (31) inside each phase
        np.testing.assert_allclose(ph[1:], ph[:-1] @ ad.T, atol=1e-9)
        lo, hi = cfg.contact_bounds(plan.legs[p])
        assert np.all(ph[:, 0:2] >= lo - 1e-7) and np.all(ph[:, 0:2] <= hi + 1e-7)
        if p + 1 < len(plan.phases):  # continuity (34): velocity carried over one Euler step
            np.testing.assert_allclose((ad @ ph[-1])[2:4], plan.phases[p + 1][0, 2:4], atol=1e-7)


def test_lipm_closed_form_divergence():
    cfg = WalkConfig()
    x = rollout(np.array([0.01, 0.0, 0.0, 0.0]), cfg.omega0, cfg.dt, 5)
    # Euler of x'' = w^2 x from rest: the eigen-combination grows by (1 + w dt) per step
    w = cfg.omega0 * cfg.dt
    comb = x[:, 0] * cfg.omega0 + x[:, 2]
    np.testing.assert_allclose(comb[1:] / comb[:-1], 1 + w, rtol=1e-12)


def _feasible_lp(cfg, x0, leg, nn1, fix_velocity):
    prob = build_contact_qp(cfg, x0, leg, nn1, np.zeros(2), fix_velocity)
    c = np.vstack([prob.C, -prob.C])
    h = np.r_[prob.hi, -prob.lo]
    r = linprog(np.zeros(prob.H.shape[0]), A_ub=c, b_ub=h, A_eq=prob.A, b_eq=prob.b,
                bounds=[(None, None)] * prob.H.shape[0], method="highs")
    return r.status == 0


def test_nn_search_returns_minimal_feasible_horizon():
    """Zero cost weights: every feasible horizon ties, so the search must return the smallest
    feasible one; feasibility of each Nn is established independently by an LP (HiGHS)."""
    cfg = WalkConfig(Qs=0.0, Qp=0.0, Np=2, Nn=12, Nn_min=1, Nn_future=None)
    # fast forward motion with the foot ahead: short steps cannot be caught by the next phase
    x0 = np.array([0.11, 0.05, -1.0, 0.0])
    feas = [n for n in range(1, cfg.Nn + 1) if _feasible_lp(cfg, x0, 2, n, True)]
    assert feas and feas[0] > 1, feas  # the constructed case has infeasible short horizons
    plan = plan_contact(cfg, x0, 2, np.zeros(2), fix_velocity=True)
    assert not isinstance(plan, tuple)
    assert plan.Nn == feas[0]
    for n in range(1, feas[0]):
        assert plan.searched[n][1] == np.inf


def test_infeasible_reports_binding_family():
    cfg = WalkConfig(Np=2, Nn=6, Nn_min=4, Nn_future=None)
    x0 = np.array([1.0, 0.14, 0.0, 0.0])  # foot far outside its box
    out = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]))
    assert isinstance(out, tuple) and out[0] is None
    from aslb_coop.walking.contact_qp import binding_family

    assert binding_family(out[1], out[2].x) in ("bounds (35)", "initial", "continuity")


def test_our_default_shorter_future_phases_and_com():
    """Our default plans later phases with Nn_future samples; the LIPM CoM is the model's."""
    import pinocchio as pin

    from aslb_coop.robots.aslb import kinematics as kin
    from aslb_coop.robots.aslb.closed_loop import tree_model
    from aslb_coop.robots.aslb.params import nominal_base_placement

    cfg = WalkConfig()
    x0 = np.r_[(np.asarray(cfg.r2_0) - cfg.com)[[0, 2]], 0.0, 0.0]
    plan = plan_contact(cfg, x0, 2, np.array([0.1, 0.0]), fix_velocity=True)
    assert plan.horizons[1:] == [cfg.nn_future] * (cfg.Np - 1)
    m = tree_model()
    placement = nominal_base_placement()
    q = kin.tree_configuration(placement, kin.inverse_kinematics(cfg.box_center_right, "right"),
                               kin.inverse_kinematics(cfg.box_center_left, "left"), m)
    com = placement.actInv(pin.centerOfMass(m, m.createData(), q))
    np.testing.assert_allclose(com, cfg.com, atol=0.005)
