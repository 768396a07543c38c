"""Monte Carlo docking sweeps: run ``ScenarioSpec`` s in local processes or on a Dask cluster.

``run_one(spec)`` simulates one scenario with the real docking sim (``uav_ugv.sim.simulate``) and
returns one flat CSV row; it never raises: a scenario that raises is recorded with
``status="error"`` and its message.  ``run_sweep`` maps it over the specs with the shared runner
:func:`coop_common.pool.run_pool` (processes, or Dask with ``scheduler`` = an address or
"local"), streams each finished row to ``on_row`` (the CSV journal) and returns the rows; Ctrl-C
stops it and returns the rows already finished (``interrupted``).
"""

from __future__ import annotations

import math
import os
import socket
import sys
import time
import traceback
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any, cast

from coop_common.errors import InputError
from coop_common.pool import PoolRun, run_pool
from uav_ugv.errors import ScenarioError
from uav_ugv.sweep.space import ScenarioSpec

if TYPE_CHECKING:
    from uav_ugv.sim import SimConfig

RESULT_COLUMNS = [
    "status", "docked", "dock_time_s", "switch_time_s", "final_ex", "final_ey", "final_ez",
    "final_error_m", "min_clearance_m", "max_thrust_n", "nmpc_ms_median", "nmpc_ms_max",
    "nmpc_ms_total", "nmpc_count", "lmpc_ms_median", "lmpc_ms_max", "lmpc_count",
    "nmpc_failures", "lmpc_failures", "solver_failures", "nonfinite_commands", "packets_lost",
    "touchdown_time_s", "touchdown_vz_mps", "touchdown_vh_mps", "impulse_ns", "peak_force_n",
    "resting_time_s", "slid_off", "go_arounds", "penetration_max_m", "approach_violation_mps",
    "disturbance_rms_error_n", "nonfinite_inputs", "crashed", "touchdowns", "relaunches",
    "outcome",
    "wall_time_s", "worker", "error",
]


def _num(x, default=math.nan) -> float:
    try:
        return float(x) if x is not None else default
    except (TypeError, ValueError):
        return default


def _get(obj, name, default=None):
    if isinstance(obj, dict):
        return obj.get(name, default)
    return getattr(obj, name, default)


def result_fields(res) -> dict:
    """Outcome columns of one ``DockResult`` (its JSON summary keys)."""
    summary = res.summary() if hasattr(res, "summary") and callable(res.summary) else res
    err = list(_get(summary, "final_position_error", None) or [math.nan] * 3)
    nm = _get(summary, "nmpc_solve_ms", None) or {}
    lm = _get(summary, "lmpc_solve_ms", None) or {}
    fails = _get(summary, "solver_failures", None)
    if isinstance(fails, dict):
        n_f, l_f = int(fails.get("nmpc", 0)), int(fails.get("lmpc", 0))
        nonfinite = int(cast(Any, fails).get("nonfinite_commands", fails.get("nan_commands", 0)))
    else:
        n_f = int(_get(summary, "nmpc_failures", 0) or 0)
        l_f = int(_get(summary, "lmpc_failures", 0) or 0)
        nonfinite = int(_get(summary, "nonfinite_commands", 0) or 0)
    docked = bool(_get(summary, "docked", False))
    td = _get(summary, "touchdown", None) or {}
    return {
        "touchdown_time_s": _num(td.get("time_s")),
        "touchdown_vz_mps": _num(_get(summary, "touchdown_vz_mps", td.get("vertical_speed_mps"))),
        "touchdown_vh_mps": _num(td.get("horizontal_speed_mps")),
        "impulse_ns": _num(td.get("impulse_ns")), "peak_force_n": _num(td.get("peak_force_n")),
        "resting_time_s": _num(_get(summary, "resting_time_s"), 0.0),
        "slid_off": bool(_get(summary, "slid_off", False)),
        "go_arounds": int(_num(_get(summary, "go_arounds"), 0)),
        "penetration_max_m": _num(_get(summary, "penetration_max_m"), 0.0),
        "approach_violation_mps": _num(_get(summary, "approach_violation_max_mps"), 0.0),
        "disturbance_rms_error_n": _num(_get(summary, "disturbance_estimate_rms_error_n")),
        "nonfinite_inputs": int(_num(_get(summary, "nonfinite_inputs"), 0)),
        "crashed": bool(_get(summary, "crashed", False)),
        "touchdowns": len(_get(summary, "touchdowns", None) or ([td] if td else [])),
        "relaunches": int(_num(_get(summary, "relaunches"), 0)),
        "outcome": str(_get(summary, "outcome", "") or ""),
        "status": "docked" if docked else "not_docked", "docked": docked,
        "dock_time_s": _num(_get(summary, "dock_time_s")),
        "switch_time_s": _num(_get(summary, "switch_time_s")),
        "final_ex": _num(err[0]), "final_ey": _num(err[1]), "final_ez": _num(err[2]),
        "final_error_m": math.sqrt(sum(_num(e) ** 2 for e in err[:3])),
        "min_clearance_m": _num(_get(summary, "min_clearance_m")),
        "max_thrust_n": _num(_get(summary, "max_thrust_n")),
        "nmpc_ms_median": _num(nm.get("median")), "nmpc_ms_max": _num(nm.get("max")),
        "nmpc_ms_total": _num(nm.get("total")), "nmpc_count": int(_num(nm.get("count"), 0)),
        "lmpc_ms_median": _num(lm.get("median")), "lmpc_ms_max": _num(lm.get("max")),
        "lmpc_count": int(_num(lm.get("count"), 0)),
        "nmpc_failures": n_f, "lmpc_failures": l_f, "solver_failures": n_f + l_f,
        "nonfinite_commands": nonfinite,
        "packets_lost": int(_num(_get(_get(summary, "faults", {}) or {}, "packets_lost"), 0)),
    }


def simulate_spec(spec: ScenarioSpec, config: SimConfig | None = None):
    """Run the real docking sim on ``spec`` (with ``config``, default ``SimConfig()``, its
    camera, ground effect and rover from ``spec.setup``) and return its ``DockResult``."""
    from dataclasses import replace

    from uav_ugv import sim
    from uav_ugv.world import scenarios

    scenario = scenarios.custom(
        quad_start=spec.quad_start, rover_start=spec.rover_start,
        rover_speed=spec.rover_speed, rover_yaw_rate=spec.rover_yaw_rate,
        duration=spec.duration_s,
    )
    st = spec.setup
    config = replace(config or sim.SimConfig(), camera=st.camera, ground_effect=st.ground_effect,
                     cooperative_rover=st.cooperative_rover)
    return sim.simulate(scenario, config, faults=spec.faults)


def run_one(spec: ScenarioSpec, simulate: Callable | None = None) -> dict:
    """One CSV row: the spec's inputs, the outcome, timings, solver failures; never raises."""
    row = spec.to_row()
    t0 = time.perf_counter()
    try:
        res = (simulate or simulate_spec)(spec)
        row.update(result_fields(res))
        row["error"] = ""
    except Exception as exc:  # a scenario that raises is a result too
        row.update({c: math.nan for c in RESULT_COLUMNS})
        tb = traceback.extract_tb(exc.__traceback__)
        where = f" at {os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else ""
        row.update(status="error", docked=False, nmpc_failures=0, lmpc_failures=0,
                   solver_failures=0, nonfinite_commands=0, packets_lost=0, go_arounds=0,
                   slid_off=False, penetration_max_m=0.0, nonfinite_inputs=0, crashed=False,
                   error=f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")[:500])
    row["wall_time_s"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


class Progress:
    """A one-line progress bar on stderr, drawn only when stderr is a terminal."""

    def __init__(self, total: int, stream=None, enabled: bool | None = None) -> None:
        self.total, self.done, self.docked, self.errors = total, 0, 0, 0
        self.stream = stream or sys.stderr
        self.enabled = self.stream.isatty() if enabled is None else enabled
        self.t0 = time.monotonic()

    def update(self, row: dict) -> None:
        self.done += 1
        self.docked += bool(row.get("docked"))
        self.errors += row.get("status") == "error"
        if not self.enabled:
            return
        frac = self.done / max(self.total, 1)
        el = time.monotonic() - self.t0
        eta = el / frac - el if frac > 0 else 0.0
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r[{bar:<30}] {self.done}/{self.total} docked {self.docked} "
                          f"errors {self.errors} {el:5.0f}s eta {eta:5.0f}s")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()


def _failed_row(spec: ScenarioSpec, exc: BaseException) -> dict:
    """The error row of a spec whose worker died."""
    return run_one(spec, simulate=_raiser(exc))


def _raiser(exc: BaseException) -> Callable:
    def f(_spec):
        raise exc
    return f


def run_sweep(specs: Iterable[ScenarioSpec], workers: int = 1, scheduler: str | None = None,
              on_row: Callable[[dict], None] | None = None,
              progress: Progress | None = None) -> PoolRun:
    """Run every spec (:func:`coop_common.pool.run_pool`); each finished row goes to
    ``on_row`` (then ``progress``) at once."""

    def collect(row: dict) -> None:
        if on_row is not None:
            on_row(row)
        if progress is not None:
            progress.update(row)

    try:
        return run_pool(specs, run_one, _failed_row, workers, scheduler, collect)
    except InputError as exc:
        raise ScenarioError(str(exc)) from None
    finally:
        if progress is not None:
            progress.close()
