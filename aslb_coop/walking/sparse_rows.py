"""Row-wise sparse matrix builder (COO triplets) for the block-banded force QP."""

from __future__ import annotations

from typing import cast

import numpy as np
import scipy.sparse as sp

_GRIDS: dict[tuple[int, ...], tuple[np.ndarray, np.ndarray]] = {}


def _grid(shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Row and column indices of every entry of a block, row-major (built once per shape)."""
    grid = _GRIDS.get(shape)
    if grid is None:
        r, c = np.indices(shape)
        grid = _GRIDS[shape] = (r.ravel(), c.ravel())
    return grid


def _filled(value, m: int) -> np.ndarray:
    """``value`` (scalar or m-vector) as a new m-vector."""
    v = np.array(value, dtype=float)
    return v if v.shape == (m,) else np.broadcast_to(v, (m,)).copy()


class RowBuilder:
    """Accumulate constraint rows ``M x (=|<=) rhs`` block by block; remember row families."""

    def __init__(self, ncols: int) -> None:
        self.ncols = ncols
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.lo: list[np.ndarray] = []
        self.hi: list[np.ndarray] = []
        self.n = 0
        self.families: dict[str, list[tuple[int, int]]] = {}

    def add(self, blocks: list[tuple[int, np.ndarray]], lo, hi=None, family: str = "") -> int:
        """Add ``m`` rows: sum_j B_j x[c_j : c_j + B_j.shape[1]] in [lo, hi] (hi=None: = lo)."""
        m = None
        for c0, blk in blocks:
            if not (isinstance(blk, np.ndarray) and blk.ndim == 2 and blk.dtype == np.float64):
                blk = np.atleast_2d(np.asarray(blk, float))
            m = blk.shape[0] if m is None else m
            r, c = _grid(blk.shape)  # every entry; the zeros are dropped in matrix()
            self.rows.append(r + self.n)
            self.cols.append(c + c0)
            self.vals.append(blk.ravel())
        m = cast(int, m)  # None only for no blocks, which broadcast_to rejects
        lo = _filled(lo, m)
        hi = lo.copy() if hi is None else _filled(hi, m)
        self.lo.append(lo)
        self.hi.append(hi)
        self.families.setdefault(family, []).append((self.n, self.n + m))
        self.n += m
        return m

    def matrix(self) -> sp.csc_matrix:
        """The rows as CSC, entries of magnitude <= 1e-14 dropped."""
        if not self.rows:
            return sp.csc_matrix((0, self.ncols))
        vals = np.concatenate(self.vals)
        keep = np.abs(vals) > 1e-14
        return sp.csc_matrix((vals[keep], (np.concatenate(self.rows)[keep],
                                           np.concatenate(self.cols)[keep])),
                             shape=(self.n, self.ncols))

    def product(self, vec: np.ndarray) -> np.ndarray:
        """M vec (one entry per row) over every stored entry (none dropped)."""
        if not self.rows:
            return np.zeros(0)
        rows = np.concatenate(self.rows)
        terms = np.concatenate(self.vals) * vec[np.concatenate(self.cols)]
        return np.bincount(rows, weights=terms, minlength=self.n)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.lo:
            return np.zeros(0), np.zeros(0)
        return np.concatenate(self.lo), np.concatenate(self.hi)

    def family_rows(self, family: str) -> np.ndarray:
        """Row indices of one family."""
        spans = self.families.get(family, [])
        if not spans:
            return np.zeros(0, dtype=int)
        return np.concatenate([np.arange(a, b) for a, b in spans])
