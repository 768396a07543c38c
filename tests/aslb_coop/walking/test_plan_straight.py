"""The open-loop plan walks at the commanded velocity: mean u_B over steps 3..end within 10 %
of u_ref as a vector, every QP solved, friction inside the pyramid; the LIPM orbit targets of
the contact cost are a true periodic LIPM solution; ``--paper`` keeps the paper's cost."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.walking.config import WalkConfig
from aslb_coop.walking.contact_qp import phase_targets
from aslb_coop.walking.lipm import orbit
from aslb_coop.walking.walk import walk
from coop_common.qp import SOLVED_STATUSES

CASES = [(0.05, 0.0, 0.0), (0.10, 0.0, 0.0), (0.15, 0.0, 0.0), (0.10, 0.0, 0.03),
         (0.10, 0.0, -0.03)]


def _check(res, u_ref, tol=0.10):
    assert res.status == "complete", res.message
    assert all(set(s.qp_status.values()) <= SOLVED_STATUSES for s in res.steps)
    assert max(s.friction_violation for s in res.steps) <= 1e-9
    assert max(s.dynamics_residual for s in res.steps) <= 1e-9
    mean = res.mean_body_velocity()  # steps 3..end
    u = np.asarray(u_ref)
    assert np.linalg.norm(mean - u) <= tol * np.linalg.norm(u), (mean, u)


@pytest.mark.parametrize("u_ref", CASES)
def test_plan_mean_velocity_is_the_reference(u_ref):
    _check(walk(WalkConfig(u_ref=u_ref), steps=10), u_ref)


def test_straight_plan_has_no_lateral_mean_and_alternating_footholds():
    res = walk(WalkConfig(u_ref=(0.1, 0.0, 0.0)), steps=10)
    assert abs(res.mean_body_velocity()[2]) <= 0.005
    # footholds (F_I z, right +) on each leg's own side from step 3 on, >= 5 cm apart; the
    # feet never cross (right z > left z in F_B at every sample)
    z = res.footholds[2:, 2]
    legs = np.array([s.contact_leg for s in res.steps])[2:]
    assert np.all(z[legs == 2] > z.mean()) and np.all(z[legs == 3] < z.mean())
    assert np.abs(np.diff(z)).min() >= 0.05
    assert (res.foot_right[:, 2] - res.foot_left[:, 2]).min() >= 0.05


@pytest.mark.parametrize("offset,u", [(0.06, 0.0), (-0.06, 0.03), (0.0, 0.1)])
def test_orbit_is_a_periodic_lipm_solution(offset, u):
    """d/dt dr = v and d/dt v = omega^2 dr (closed form derivative), the foot at ``offset`` at
    the switches (u = 0), mean body velocity -mean(v) = u over the phase (continuous)."""
    cfg = WalkConfig()
    w, dt, nn = cfg.omega0, cfg.dt, 5
    x = orbit(w, dt, nn, offset, u)
    fine = orbit(w, dt / 1000, 1000 * nn + 1, offset, u * (1000 * nn + 1) / (1000 * nn))
    T = nn * dt
    s = np.arange(nn) * dt - T / 2
    c, e = offset / np.cosh(w * T / 2), -u * T / (2 * np.sinh(w * T / 2))
    np.testing.assert_allclose(x[:, 1], w * (c * np.sinh(w * s) + e * np.cosh(w * s)))
    # d/dt of that velocity (differentiated by hand) is omega^2 dr: the LIPM (30)
    np.testing.assert_allclose(w**2 * (c * np.cosh(w * s) + e * np.sinh(w * s)),
                               w**2 * x[:, 0])
    # mean velocity over the whole phase [0, T] from the fine sampling
    np.testing.assert_allclose(-np.trapezoid(fine[:, 1], dx=dt / 1000) / T, u, atol=1e-4)
    if u == 0.0:
        np.testing.assert_allclose(x[0, 0], offset)
        np.testing.assert_allclose(x[0, 1], -fine[-1, 1], atol=1e-3)  # v turns sign


def test_paper_config_keeps_the_paper_cost():
    cfg = WalkConfig.paper()
    u = np.array([0.1, 0.02])
    r_t, v_t = phase_targets(cfg, 7, 2, u)
    np.testing.assert_array_equal(r_t, 0.0)
    np.testing.assert_array_equal(v_t, np.tile(-u, (7, 1)))
    assert cfg.nn_search_max == cfg.Nn == 20 and cfg.path_gain == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("u_ref", [(0.10, 0.0, 0.0), (0.10, 0.0, 0.03)])
def test_plan_20_steps_completes(u_ref):
    """20 steps: every QP solved, friction and dynamics rows kept (the mean velocity is not
    asserted: the forward speed oscillates with a period of ~10 steps, docs/walking.md)."""
    res = walk(WalkConfig(u_ref=u_ref), steps=20)
    _check(res, u_ref, tol=np.inf)


#: the predicted forward path feedback (docs/walking.md): steadier over 20 steps
PREDICTED = dict(path_predict=True, path_gain=5.0, height_gain=4.0, Nn_max=6)


@pytest.mark.slow
@pytest.mark.parametrize("u_ref", [(0.10, 0.0, 0.0), (0.10, 0.0, -0.03)])
def test_predicted_path_feedback_tracks_over_20_steps(u_ref):
    _check(walk(WalkConfig(u_ref=u_ref, **PREDICTED), steps=20), u_ref)
