"""Median timing harness with the Python call overhead measured separately.

Conventions
-----------
* Every call is timed on its own with ``time.perf_counter_ns`` around it; the statistic is the
  median over ``n`` calls [us] (robust to the noise of a shared machine), after ``warmup`` calls.
* The *Python overhead* is the median of the same loop around an empty Python function taking
  the same arguments: the cost of the loop, the two timer reads and one Python call.
* The *dispatch overhead* of a Pinocchio function is the median of the same function on an empty
  model (``nv = 0``): Boost.Python dispatch and argument conversion, with no C++ work.
  ``net_us = median_us - dispatch_us`` (floored at 0) estimates the C++ cost.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Timing:
    """Statistics of one timed callable [us]."""

    median_us: float
    p10_us: float
    p90_us: float
    min_us: float
    calls: int

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def time_calls(fn: Callable[..., Any], args: Sequence[Any] = (), n: int = 1000,
               warmup: int = 20) -> Timing:
    """Time ``fn(*args)`` ``n`` times, each call on its own; median and spread [us]."""
    if n < 1:
        raise ValueError("n must be positive")
    clock = time.perf_counter_ns
    for _ in range(warmup):
        fn(*args)
    out = np.empty(n, dtype=np.int64)
    for i in range(n):
        t0 = clock()
        fn(*args)
        out[i] = clock() - t0
    us = out.astype(float) * 1e-3
    p10, med, p90 = np.percentile(us, [10, 50, 90])
    return Timing(float(med), float(p10), float(p90), float(us.min()), n)


def _noop(*_args: Any) -> None:
    """An empty function: what a call costs when it does nothing."""


def python_overhead(n_args: int = 3, n: int = 5000) -> Timing:
    """Loop + timer + one empty Python call with ``n_args`` arguments [us]."""
    return time_calls(_noop, (None,) * n_args, n=n)


def net(t: Timing, overhead: Timing) -> float:
    """C++ cost estimate ``t.median - overhead.median`` floored at 0 [us]."""
    return max(0.0, t.median_us - overhead.median_us)


def machine_info() -> dict[str, Any]:
    """CPU model (from /proc/cpuinfo), core count and load average at the time of the call."""
    import os
    import platform

    cpu = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = list(os.getloadavg())
    except OSError:
        load = []
    return {
        "cpu_model": cpu,
        "nproc": os.cpu_count(),
        "loadavg": load,
        "python": platform.python_version(),
        "platform": platform.platform(),
    }


def versions() -> dict[str, str]:
    """Versions of the libraries whose speed is measured."""
    out: dict[str, str] = {}
    for mod, attr in (("pinocchio", "__version__"), ("casadi", "__version__"),
                      ("proxsuite", "__version__"), ("osqp", "__version__"),
                      ("scipy", "__version__"), ("numpy", "__version__")):
        try:
            m = __import__(mod)
            out[mod] = str(getattr(m, attr, "?"))
        except Exception as err:  # noqa: BLE001 - a missing library is reported, not fatal
            out[mod] = f"unavailable ({type(err).__name__})"
    try:
        from importlib.metadata import version

        out["adam-robotics"] = version("adam-robotics")
    except Exception:  # noqa: BLE001
        out["adam-robotics"] = "unavailable"
    return out
