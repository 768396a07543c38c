"""Rows of a Monte Carlo sweep on disk: a CSV journal written as runs finish, and grouping.

Cells: booleans as ``true``/``false``, NaN and None as empty, floats with full precision.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TypeVar

import numpy as np

__all__ = ["CsvJournal", "cell", "groups", "journaled", "write_csv"]


def cell(v) -> str:
    """One CSV cell."""
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "" if math.isnan(v) else repr(v)
    return "" if v is None else str(v)


class CsvJournal:
    """Append rows to ``path`` as they finish (header first; flushed per row)."""

    def __init__(self, path: str | Path, columns: Sequence[str]) -> None:
        self.path = Path(path)
        self.columns = list(columns)
        self._fh = open(self.path, "w", newline="")  # noqa: SIM115 - closed in close()
        self._w = csv.writer(self._fh)
        self._w.writerow(self.columns)
        self._fh.flush()

    def write(self, row: dict) -> None:
        self._w.writerow([cell(row.get(c)) for c in self.columns])
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def write_csv(path: str | Path, rows: Sequence[dict], columns: Sequence[str]) -> None:
    """All rows sorted by their ``index``."""
    j = CsvJournal(path, columns)
    try:
        for r in sorted(rows, key=lambda r: r.get("index", 0)):
            j.write(r)
    finally:
        j.close()


def groups(rows: Sequence[dict], key: str, max_distinct: int = 8, n_bins: int = 6):
    """(level, rows) per distinct value of ``key``, or per equal-width bin (its centre)."""
    vals = np.array([float(r[key]) for r in rows])
    uniq = np.unique(vals)
    if uniq.size <= max_distinct:
        return [(float(u), [r for r, v in zip(rows, vals, strict=True) if v == u]) for u in uniq]
    edges = np.linspace(vals.min(), vals.max(), n_bins + 1)
    idx = np.clip(np.digitize(vals, edges[1:-1]), 0, n_bins - 1)
    return [(float(0.5 * (edges[b] + edges[b + 1])),
             [r for r, i in zip(rows, idx, strict=True) if i == b])
            for b in range(n_bins) if np.any(idx == b)]


R = TypeVar("R")


def journaled(out: Path, columns: Sequence[str], run: Callable[[Callable[[dict], None]], R]
              ) -> R:
    """``run(on_row)`` with every finished row appended to ``out/results.partial.csv`` (kept
    if the run is killed). If ``run`` raises before any row, no trace is left: the journal is
    removed, and ``out`` too when this call created it. The caller removes the journal once
    its final outputs are written."""
    created = not out.exists()
    out.mkdir(parents=True, exist_ok=True)
    path = out / "results.partial.csv"
    journal = CsvJournal(path, columns)
    written: list[int] = []

    def on_row(row: dict) -> None:
        journal.write(row)
        written.append(1)

    try:
        result = run(on_row)
    except BaseException:
        journal.close()
        if not written:  # nothing to keep
            path.unlink(missing_ok=True)
            if created:
                out.rmdir()
        raise
    journal.close()
    return result
