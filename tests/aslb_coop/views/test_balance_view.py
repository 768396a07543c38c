"""The balance page's support polygon: the convex hull of the contacts' ground points."""

from __future__ import annotations

import numpy as np

from aslb_coop.views.balance_view import support_polygon


def test_two_side_by_side_soles_span_their_bounding_rectangle():
    soles = [np.array([[x, y, 0.0] for x in (-0.1, 0.1) for y in (c - 0.065, c + 0.065)])
             for c in (-0.085, 0.085)]
    loop = support_polygon(np.vstack(soles))
    assert np.array_equal(loop[0], loop[-1]) and loop.shape == (5, 3)   # closed, 4 corners
    assert {tuple(np.round(p[:2], 6)) for p in loop} == {
        (-0.1, -0.15), (0.1, -0.15), (0.1, 0.15), (-0.1, 0.15)}


def test_four_feet_and_collinear_feet():
    feet = np.array([[0.2, 0.15, 0], [0.2, -0.15, 0], [-0.2, 0.15, 0], [-0.2, -0.15, 0],
                     [0.0, 0.0, 0]])                   # an inner point is left out
    assert support_polygon(feet).shape == (5, 3)
    line = np.array([[0.0, 0.0, 0], [0.1, 0.0, 0], [0.2, 0.0, 0]])
    seg = support_polygon(line)
    assert {tuple(p[:2]) for p in seg} == {(0.0, 0.0), (0.2, 0.0)}
