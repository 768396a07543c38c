"""Where each variable of the force QP sits: agents' state offsets, the interleaved layout.

Agents by paper number: 1 body (nv 6), 2 right leg (nv 9), 3 left leg (nv 9); stacked state
x_k = [x_1; x_2; x_3] (24); node wrenches W_1..W_4 (4 x 6) at the interface nodes.
"""

from __future__ import annotations

import numpy as np

NV = (6, 9, 9)
OFF = (0, 6, 15)
NX = 24
NODE_OF_LEG = {2: 2, 3: 3}  # agent -> node index (0-based) of its interface node


class ForceLayout:
    """Variables interleaved per sample, [x_k (24), F_k (3), W_k (24)], then x_{N+1}: keeps the
    KKT matrix block-banded (a stage-wise ordering; ProxSuite factorises it with little fill)."""

    STRIDE = NX + 3 + 24

    def __init__(self, n: int) -> None:
        self.N = n
        self.size = self.STRIDE * n + NX

    def x(self, k: int, a: int = 0) -> int:
        return self.STRIDE * k + OFF[a]

    def f(self, k: int) -> int:
        return self.STRIDE * k + NX

    def w(self, k: int, node: int = 0) -> int:
        return self.STRIDE * k + NX + 3 + 6 * node

    def pack(self, x: np.ndarray, F: np.ndarray, W: np.ndarray) -> np.ndarray:
        v = np.zeros(self.size)
        for k in range(self.N):
            v[self.x(k):self.x(k) + NX] = x[k]
            v[self.f(k):self.f(k) + 3] = F[k]
            v[self.w(k):self.w(k) + 24] = W[k].reshape(-1)
        v[self.x(self.N):] = x[self.N]
        return v


def unpack(lay: ForceLayout, v: np.ndarray):
    """(x (N+1,24), F (N,3), W (N,4,6)) from a full variable vector."""
    n = lay.N
    x = np.array([v[lay.x(k):lay.x(k) + NX] for k in range(n + 1)])
    F = np.array([v[lay.f(k):lay.f(k) + 3] for k in range(n)])
    W = np.array([v[lay.w(k):lay.w(k) + 24].reshape(4, 6) for k in range(n)])
    return x, F, W
