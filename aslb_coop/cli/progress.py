"""The progress callbacks of the long simulations (``walk --simulate``, ``balance``).

The loops call ``progress(...)`` every control tick and never print; these callbacks redraw a
:class:`coop_common.progress.ProgressLine` on stderr at most ``max_rate`` times per second of
wall time (shown on a terminal only, never under ``--json``) and clear it at the end.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TextIO

from coop_common.progress import ProgressLine


class ThrottledProgress:
    """``progress(*values)`` shows ``fmt(*values)`` at most ``max_rate`` [1/s] times per
    second of ``clock`` [s]; a context manager that clears the line on exit."""

    def __init__(self, fmt: Callable[..., str], quiet: bool = False,
                 stream: TextIO | None = None, max_rate: float = 10.0,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.line = ProgressLine(stream=stream, quiet=quiet)
        self.fmt, self.interval, self.clock = fmt, 1.0 / max_rate, clock
        self.last = -float("inf")

    def __call__(self, *values: float) -> None:
        if not self.line.enabled:
            return
        now = self.clock()
        if now - self.last < self.interval:
            return
        self.last = now
        self.line.update(self.fmt(*values))

    def __enter__(self) -> ThrottledProgress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.line.close()


def walk_progress(steps: int, quiet: bool = False, stream: TextIO | None = None,
                  **kw) -> ThrottledProgress:
    """``progress(k, t)`` of a walk of ``steps`` steps: 'step k/N, sim t = x s'."""
    return ThrottledProgress(lambda k, t: f"step {int(k)}/{steps}, sim t = {t:.2f} s", quiet,
                             stream, **kw)


def balance_progress(duration: float, quiet: bool = False, stream: TextIO | None = None,
                     **kw) -> ThrottledProgress:
    """``progress(t)`` of a balance of ``duration`` [s]: 'sim t = x / D s'."""
    return ThrottledProgress(lambda t: f"sim t = {t:.2f} / {duration:g} s", quiet, stream, **kw)


__all__ = ["ThrottledProgress", "balance_progress", "walk_progress"]
