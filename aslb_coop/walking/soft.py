"""Soft inequality bounds: ``lo <= C x <= hi`` relaxed by slacks ``s >= 0`` with a large weight.

The relaxed problem over ``[x; s]`` (one slack per bound row):

    min 1/2 x'Hx + g'x + 1/2 w |s|^2   s.t.  A x = b,  C x + s >= lo,  C x - s <= hi,  s >= 0,

is feasible whenever the equalities are, so a planner started from a measured (not planned)
state always returns a plan; ``max(s)`` [problem units] reports how far the bounds were broken.
"""

from __future__ import annotations

import numpy as np

BIG = 1e20


def soften(H, g, A, C, lo, hi, weight: float):
    """(H', g', A', C', lo', hi') of the slack-relaxed problem; slacks are the last C.rows."""
    n, m = H.shape[0], C.shape[0]
    H2 = np.zeros((n + m, n + m))
    H2[:n, :n] = H
    H2[n:, n:] = weight * np.eye(m)
    g2 = np.r_[g, np.zeros(m)]
    A2 = None if A is None else np.hstack([A, np.zeros((A.shape[0], m))])
    eye = np.eye(m)
    C2 = np.vstack([np.hstack([C, eye]), np.hstack([C, -eye]),
                    np.hstack([np.zeros((m, n)), eye])])
    lo2 = np.r_[lo, np.full(m, -BIG), np.zeros(m)]
    hi2 = np.r_[np.full(m, BIG), hi, np.full(m, BIG)]
    return H2, g2, A2, C2, lo2, hi2


__all__ = ["soften"]
