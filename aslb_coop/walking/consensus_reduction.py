"""The force QP's consensus equalities (26) solved in closed form: corrections d = s + T xi.

Each consensus block (the rows of one ``RowBuilder.add``: the state or the wrench consensus
of one sample) acts on one contiguous column range c and reads R d[c] = r. Its solutions are
d[c] = R^+ r + Z xi_c, Z an orthonormal basis of ker R (computed once per distinct block: the
blocks repeat every sample and every step); columns outside every block stay free (T = I
there). Substituting d into the QP

    min 1/2 d'Hd + g'd   s.t.   A d = b,   l <= C d <= u

gives the same QP on xi, with the consensus rows gone (they then hold to round-off) and the
other rows of A kept: about half the variables and rows of the force QP, the same minimiser.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

_BASES: dict[tuple[tuple[int, ...], bytes], tuple[np.ndarray, np.ndarray]] = {}
#: T and the kept rows per structure (sizes, spans, column ranges and bases), with the bases
#: they were built from (kept alive, so their ids stay unique) and the reduced Hessians T'HT
#: already formed (the force QP's H depends on its configuration only)
_STRUCTURES: dict[tuple, tuple[sp.csc_matrix, np.ndarray, list, dict]] = {}


def nullspace_and_pinv(block: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Z, R^+) of a consensus block R (m x c): an orthonormal basis of ker R (c x (c - rank))
    and the pseudo-inverse (c x m), memoised on the block's values."""
    key = (block.shape, block.tobytes())
    out = _BASES.get(key)
    if out is None:
        _, sv, vh = np.linalg.svd(block)  # ker R from the SVD, as scipy.linalg.null_space
        rank = int(np.sum(sv > max(block.shape) * np.finfo(float).eps * sv.max(initial=0.0)))
        z = vh[rank:].T.copy()
        z[np.abs(z) < 1e-14] = 0.0  # round-off of the SVD: no spurious fill
        out = (z, np.linalg.pinv(block))
        for a in out:
            a.setflags(write=False)
        if len(_BASES) > 256:
            _BASES.clear()
        _BASES[key] = out
    return out


@dataclass
class ConsensusReduction:
    """d = shift + T xi, and the rows of A that stay in the reduced QP."""

    T: sp.csc_matrix        # (n, n_reduced)
    shift: np.ndarray       # (n,)
    kept_rows: np.ndarray   # indices of the rows of A not solved in closed form
    a_kept: sp.csr_matrix   # those rows of A
    hessians: dict          # T'HT per H (its pattern and values), shared by one structure

    def full(self, xi: np.ndarray) -> np.ndarray:
        """Corrections of every variable from the reduced ones."""
        return self.shift + self.T @ xi

    def reduce(self, H, g, b, C, lo, hi):
        """(H, g, A, b, C, lo, hi) of the QP on xi (sparse CSC matrices), from the full QP's
        (H, g, b, C, lo, hi) and its A given to :func:`consensus_reduction`."""
        T, s = self.T, self.shift
        a_kept = self.a_kept
        cs = C @ s
        h = sp.csc_matrix(H)
        key = (h.indptr.tobytes(), h.indices.tobytes(), h.data.tobytes())
        hr = self.hessians.get(key)
        if hr is None:
            if len(self.hessians) > 16:
                self.hessians.clear()
            hr = self.hessians[key] = (T.T @ h @ T).tocsc()
        return (hr.copy(), T.T @ (g + h @ s), (a_kept @ T).tocsc(),
                b[self.kept_rows] - a_kept @ s, (C @ T).tocsc(), lo - cs, hi - cs)


def consensus_reduction(A: sp.spmatrix, b: np.ndarray,
                        spans: list[tuple[int, int]]) -> ConsensusReduction:
    """The reduction solving the rows ``spans`` (each [start, end) of A, one block on one
    contiguous column range; ranges of different spans must not overlap) in closed form."""
    a = sp.csr_matrix(A)
    indptr, indices, data = a.indptr, a.indices, a.data
    n = a.shape[1]
    shift = np.zeros(n)
    segments = []
    solved = np.zeros(a.shape[0], dtype=bool)
    for r0, r1 in spans:
        lo, hi = indptr[r0], indptr[r1]
        if hi == lo:
            continue
        cols = indices[lo:hi]
        c0, c1 = int(cols.min()), int(cols.max()) + 1
        block = np.zeros((r1 - r0, c1 - c0))
        block[np.repeat(np.arange(r1 - r0), np.diff(indptr[r0:r1 + 1])), cols - c0] = \
            data[lo:hi]
        z, pinv = nullspace_and_pinv(block)
        shift[c0:c1] = pinv @ b[r0:r1]
        segments.append((c0, c1, z))
        solved[r0:r1] = True
    segments.sort(key=lambda seg: seg[0])
    key = (a.shape, tuple(spans), tuple((c0, c1, id(z)) for c0, c1, z in segments))
    cached = _STRUCTURES.get(key)
    if cached is None:
        if len(_STRUCTURES) > 64:
            _STRUCTURES.clear()
        cached = _STRUCTURES[key] = (_substitution(n, segments), np.flatnonzero(~solved),
                                     [z for _, _, z in segments], {})
    T, kept, _, hessians = cached
    return ConsensusReduction(T, shift, kept, a[kept], hessians)


def _substitution(n: int, segments: list) -> sp.csc_matrix:
    """T (n x n_reduced): Z on each segment's columns, the identity elsewhere, in column
    order."""
    rows, cols, vals = [], [], []
    col = 0   # next reduced variable
    free = 0  # first full column not yet mapped
    for c0, c1, z in segments:
        if c0 < free:
            raise ValueError("consensus blocks overlap in their columns")
        ident = np.arange(free, c0)
        rows.append(ident)
        cols.append(col + np.arange(ident.size))
        vals.append(np.ones(ident.size))
        col += ident.size
        r, c = np.nonzero(z)
        rows.append(c0 + r)
        cols.append(col + c)
        vals.append(z[r, c])
        col += z.shape[1]
        free = c1
    ident = np.arange(free, n)
    rows.append(ident)
    cols.append(col + np.arange(ident.size))
    vals.append(np.ones(ident.size))
    col += ident.size
    return sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(n, col))
