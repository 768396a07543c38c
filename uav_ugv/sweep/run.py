"""Monte Carlo docking sweeps: run ``ScenarioSpec`` s in local processes or on a Dask cluster.

``run_one(spec)`` simulates one scenario with the real docking sim (``uav_ugv.sim.simulate``) and
returns one flat CSV row; it never raises: a scenario that raises is recorded with
``status="error"`` and its message.  ``run_sweep`` maps it over the specs with a
``ProcessPoolExecutor`` (default) or a ``dask.distributed.Client`` (``scheduler`` = address, or
"local" for a ``LocalCluster``), streams each finished row to ``on_row`` (the CSV journal) and
returns the rows; Ctrl-C stops it and returns the rows already finished (``interrupted``).
"""

from __future__ import annotations

import math
import os
import signal
import socket
import sys
import time
import traceback
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, cast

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

    from uav_ugv import scenarios, sim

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


@dataclass
class SweepRun:
    """Rows finished (in completion order), whether Ctrl-C cut the sweep, and the backend used."""

    rows: list[dict]
    interrupted: bool
    backend: str
    wall_time_s: float


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C is handled by the parent (which terminates the workers), and
    SIGTERM kills (the parent's SIGTERM handler is inherited through fork)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _pool_rows(specs: list[ScenarioSpec], workers: int,
               on_row: Callable[[dict], None]) -> list[ScenarioSpec]:
    """Run ``specs`` with at most ``workers`` in flight; return the specs that were running when
    a worker process died (the pool is then given up)."""
    ex = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)
    todo = list(reversed(specs))
    pending: dict = {}
    try:
        while todo or pending:
            while todo and len(pending) < workers:
                spec = todo.pop()
                pending[ex.submit(run_one, spec)] = spec
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                spec = pending.pop(fut)
                if isinstance(fut.exception(), BrokenProcessPool):
                    return [spec, *pending.values(), *reversed(todo)]
                on_row(_future_row(fut.result, spec))
        return []
    except KeyboardInterrupt:
        for proc in list(getattr(ex, "_processes", {}).values()):  # do not wait for them
            proc.terminate()
        raise
    finally:
        ex.shutdown(wait=False, cancel_futures=True)


def _local(specs: list[ScenarioSpec], workers: int, on_row: Callable[[dict], None]) -> None:
    """Process pool; after a worker crash (e.g. a segfault in a solver) the specs that were in
    flight are re-run one by one in a fresh single-worker pool, the one that crashes again is
    recorded as an error row, and the others go on in a fresh pool."""
    if workers == 1:  # in-process: no pickling, easy debugging
        for spec in specs:
            on_row(run_one(spec))
        return
    todo = list(specs)
    while todo:
        left = _pool_rows(todo, workers, on_row)
        if not left:
            return
        suspects, todo = left[:workers], left[workers:]
        for spec in suspects:
            if _pool_rows([spec], 1, on_row):
                on_row(run_one(spec, simulate=_raiser(
                    BrokenProcessPool("the worker process died running this scenario"))))


def _future_row(get: Callable[[], dict], spec: ScenarioSpec) -> dict:
    """The row of a finished future; a lost worker becomes an error row of its spec."""
    try:
        return get()
    except Exception as exc:  # e.g. BrokenProcessPool, a killed Dask worker
        return run_one(spec, simulate=_raiser(exc))


def _raiser(exc: BaseException) -> Callable:
    def f(_spec):
        raise exc
    return f


def _dask(specs: list[ScenarioSpec], scheduler: str, workers: int,
          on_row: Callable[[dict], None]) -> None:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as exc:  # pragma: no cover - dask is a declared dependency
        raise ScenarioError(f"--scheduler needs dask.distributed: {exc}") from None
    cluster = None
    try:
        if scheduler == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(scheduler, timeout="5s")
    except (OSError, TimeoutError, ValueError) as exc:
        if cluster is not None:
            cluster.close()
        raise ScenarioError(f"cannot connect to Dask scheduler '{scheduler}': {exc}") from None
    try:
        futs = {client.submit(run_one, s, pure=False): s for s in specs}
        for fut in as_completed(list(futs)):
            on_row(_future_row(fut.result, futs[fut]))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _term_as_interrupt():
    """SIGTERM -> KeyboardInterrupt while sweeping (main thread only); returns the old handler."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise KeyboardInterrupt

    return signal.signal(signal.SIGTERM, handler)


def run_sweep(specs: Iterable[ScenarioSpec], workers: int = 1, scheduler: str | None = None,
              on_row: Callable[[dict], None] | None = None,
              progress: Progress | None = None) -> SweepRun:
    """Run every spec; each finished row goes to ``on_row`` (then ``progress``) at once."""
    specs = list(specs)
    if workers < 1:
        raise ScenarioError(f"--workers must be >= 1, got {workers}")
    rows: list[dict] = []

    def collect(row: dict) -> None:
        rows.append(row)
        if on_row is not None:
            on_row(row)
        if progress is not None:
            progress.update(row)

    t0 = time.perf_counter()
    interrupted = False
    restore = _term_as_interrupt()
    backend = f"dask:{scheduler}" if scheduler else f"processes:{workers}"
    try:
        if scheduler:
            _dask(specs, scheduler, workers, collect)
        else:
            _local(specs, workers, collect)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if restore is not None:
            signal.signal(signal.SIGTERM, restore)
        if progress is not None:
            progress.close()
    return SweepRun(rows, interrupted, backend, time.perf_counter() - t0)
