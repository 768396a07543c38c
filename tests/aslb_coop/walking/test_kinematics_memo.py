"""The memoised passive angles and passive Jacobian equal the closed form evaluated every call."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.params import INITIAL_FEET, LEGS, PARAMS


def _angles(leg: str, rng: np.random.Generator, n: int) -> np.ndarray:
    nominal = kin.inverse_kinematics(INITIAL_FEET[leg], leg)
    return nominal + rng.uniform(-0.3, 0.3, size=(n, 3))


@pytest.mark.parametrize("leg", LEGS)
def test_memo_equals_closed_form(leg, rng):
    """Bit for bit, first and repeated calls, by leg name and by the model's geometry."""
    for th in _angles(leg, rng, 200):
        plain = kin.passive_angles_closed_form(th, leg)
        for _ in range(2):
            assert kin.passive_angles(th, leg) == plain
            assert kin.passive_angles(th, PARAMS.leg(leg)) == plain
            np.testing.assert_array_equal(kin.passive_jacobian(th, leg),
                                          kin.passive_jacobian_closed_form(th, leg))


@pytest.mark.parametrize("leg", LEGS)
def test_memoised_jacobian_is_the_derivative(leg, rng):
    """Central differences of the (memoised) passive angles match the memoised J_pa."""
    h = 1e-6
    for th in _angles(leg, rng, 20):
        jac = kin.passive_jacobian(th, leg)
        fd = np.zeros((2, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = h
            fd[:, j] = (np.array(kin.passive_angles(th + e, leg))
                        - np.array(kin.passive_angles(th - e, leg))) / (2 * h)
        np.testing.assert_allclose(jac, fd, atol=1e-7)


def test_returned_jacobian_is_a_copy(rng):
    th = _angles("right", rng, 1)[0]
    first = kin.passive_jacobian(th, "right")
    first[:] = 123.0
    np.testing.assert_array_equal(kin.passive_jacobian(th, "right"),
                                  kin.passive_jacobian_closed_form(th, "right"))


def test_other_geometry_bypasses_the_memo(rng):
    """A modified leg geometry of the same name gets its own closed form, not the memo's."""
    th = _angles("left", rng, 1)[0]
    base = PARAMS.leg("left")
    other = dataclasses.replace(base, a3=base.a3 * 1.02)
    kin.passive_angles(th, "left")  # fill the memo for the model's leg
    assert kin.passive_angles(th, other) == kin.passive_angles_closed_form(th, other)
    assert kin.passive_angles(th, other) != kin.passive_angles(th, "left")


def test_memo_keeps_the_input_checks():
    with pytest.raises(kin.InputError):
        kin.passive_angles([0.0, np.nan, 0.0], "right")
    with pytest.raises(kin.InputError):
        kin.passive_angles([0.0, 0.1], "right")
    with pytest.raises(kin.ClosureFailure):  # the loop cannot close: raised, never memoised
        kin.passive_angles([0.0, -2.0, -1.5], "right")
    with pytest.raises(kin.ClosureFailure):
        kin.passive_angles([0.0, -2.0, -1.5], "right")
