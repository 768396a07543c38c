"""Null-space task prioritisation, eq. (71)-(84)."""

from __future__ import annotations

import numpy as np
import pytest

from uav_ugv.control import priority as pr
from uav_ugv.errors import ScenarioError


def _random_tasks(rng, nst=8, sizes=(2, 3, 2)):
    return [rng.normal(size=(k, nst)) for k in sizes]


def test_recursion_is_linear_map_psi(rng):
    ms = _random_tasks(rng)
    psi, phis = pr.nullspace_recursion(ms)
    eps = [rng.normal(size=m.shape[0]) for m in ms]
    s_direct = pr.prioritized_velocity(ms, eps)
    np.testing.assert_allclose(psi @ np.concatenate(eps), s_direct, atol=1e-10)
    # Phi_t projects onto the null space of all tasks up to t
    for t, phi in enumerate(phis):
        for m in ms[: t + 1]:
            np.testing.assert_allclose(m @ phi, 0, atol=1e-10)
        np.testing.assert_allclose(phi @ phi, phi, atol=1e-10)


def test_higher_priority_unaffected_by_lower(rng):
    # overlapping, jointly infeasible tasks: 7 task rows in a 5-dim space
    ms = _random_tasks(rng, nst=5, sizes=(2, 3, 2))
    psi, _ = pr.nullspace_recursion(ms)
    e1 = rng.normal(size=2)
    for _ in range(5):
        e2, e3 = rng.normal(size=3), rng.normal(size=2)
        s = psi @ np.concatenate([e1, e2, e3])
        np.testing.assert_allclose(ms[0] @ s, e1, atol=1e-10)  # task 1 exact
        # task 2 exact too (2 + 3 = 5 rows fit), task 3 cannot change tasks 1-2
        np.testing.assert_allclose(ms[1] @ s, e2, atol=1e-9)
    s_a = psi @ np.concatenate([e1, e2, np.zeros(2)])
    s_b = psi @ np.concatenate([e1, e2, rng.normal(size=2)])
    np.testing.assert_allclose(ms[0] @ s_a, ms[0] @ s_b, atol=1e-10)
    np.testing.assert_allclose(ms[1] @ s_a, ms[1] @ s_b, atol=1e-9)


def test_state_subset_tasks_remark1_ordering():
    for a in (1.0, 0.5, 2.0):
        order = pr.ordered_subsets(pr.DEFAULT_PRIORITIES)
        assert order == ["e", "p", "v", "w"]
        ms = [pr.task_matrix(pr.SUBSETS[s], 12, a) for s in order]
        psi, _ = pr.nullspace_recursion(ms)
        g = pr.gammas(psi, [3, 3, 3, 3])
        assert np.all(np.diff(g) <= 1e-12)  # gamma_1 >= ... >= gamma_T
        np.testing.assert_allclose(g, 1.0 / (2 * a * a))  # closed form (disjoint subsets)
        # each task is achieved exactly: M_t Psi eps = eps_t
        e = np.arange(12.0)
        for t, m in enumerate(ms):
            np.testing.assert_allclose(m @ psi @ e, e[3 * t: 3 * t + 3], atol=1e-12)


def test_state_error_weight_closed_form(rng):
    q = rng.normal(size=(12, 12))
    qs = q @ q.T
    w = pr.state_error_weight(qs, a_ij=0.7)
    np.testing.assert_allclose(w, qs / 2, atol=1e-10)
    dx = rng.normal(size=12)
    order = pr.ordered_subsets(None)
    eps = 0.7 * np.concatenate([dx[pr.SUBSETS[s]] for s in order])
    ms = [pr.task_matrix(pr.SUBSETS[s], 12, 0.7) for s in order]
    psi, _ = pr.nullspace_recursion(ms)
    assert eps @ pr.task_weight(psi, qs) @ eps == pytest.approx(dx @ w @ dx)
    lw = pr.lifted_weight(w, 3)
    assert lw.shape == (36, 36) and np.allclose(lw[12:24, 12:24], w)


def test_edge_weight_from_graph():
    assert pr.docking_edge_weight() == pytest.approx(1.0)


def test_bad_priorities():
    with pytest.raises(ScenarioError):
        pr.ordered_subsets({"p": 1, "v": 1})
    with pytest.raises(ScenarioError):
        pr.ordered_subsets({"x": 1})
