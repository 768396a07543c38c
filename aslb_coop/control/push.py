"""External pushes on the body: ``FX,FY,FZ@T+D`` specs (world force [N], start T [s],
duration D [s])."""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from aslb_coop.errors import InputError

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_SPEC = re.compile(rf"^\s*({_NUM}),({_NUM}),({_NUM})@({_NUM})\+({_NUM})\s*$")


@dataclass(frozen=True)
class Push:
    """A world-frame force [N] on the body origin from t0 [s] for duration [s]."""

    force: tuple[float, float, float]
    t0: float
    duration: float

    def active(self, t: float) -> bool:
        return self.t0 <= t < self.t0 + self.duration


def parse_push(spec: str) -> Push:
    """Parse ``FX,FY,FZ@T+D``; InputError (one line) on anything else."""
    m = _SPEC.match(str(spec))
    if m is None:
        raise InputError(f"--push '{spec}': expected FX,FY,FZ@T+D (force N, start s, "
                         "duration s), e.g. 0,8,0@2.0+0.1")
    fx, fy, fz, t0, d = (float(x) for x in m.groups())
    if not all(np.isfinite([fx, fy, fz, t0, d])) or t0 < 0 or d <= 0:
        raise InputError(f"--push '{spec}': start must be >= 0 s and duration > 0 s")
    return Push((fx, fy, fz), t0, d)


def push_force(pushes: list[Push] | tuple[Push, ...], t: float) -> np.ndarray:
    """Sum of the active pushes at t [s] (world, N)."""
    f = np.zeros(3)
    for p in pushes:
        if p.active(t):
            f += np.asarray(p.force)
    return f


__all__ = ["Push", "parse_push", "push_force"]
