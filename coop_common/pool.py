"""Run many independent jobs that each return one row, in local processes or on Dask.

The Monte Carlo sweeps of both packages (docking scenarios, randomised walks) share this
runner. ``run_pool(items, work, failed)`` maps the module-level function ``work(item) -> row``
over ``items`` with a ``ProcessPoolExecutor`` (``workers`` processes; 1: in-process, no
pickling) or a ``dask.distributed.Client`` (``scheduler`` = an address, or "local" for a
``LocalCluster``), streams each finished row to ``on_row`` at once (the caller's CSV journal)
and returns them. ``work`` is expected not to raise; a job whose worker died (a segfault in a
solver, a killed Dask worker) becomes ``failed(item, exc)``. After a worker process dies, the
jobs that were in flight are re-run one by one, so only the one that crashes again is lost.
Ctrl-C or SIGTERM stop the sweep and return the rows already finished (``interrupted``).
"""

from __future__ import annotations

import signal
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, TypeVar

from coop_common.errors import InputError

__all__ = ["PoolRun", "run_pool"]

T = TypeVar("T")
Row = dict[str, Any]


@dataclass
class PoolRun:
    """Rows finished (in completion order), whether Ctrl-C cut the run, the backend used."""

    rows: list[Row]
    interrupted: bool
    backend: str
    wall_time_s: float


def _ignore_sigint() -> None:
    """Worker initializer: Ctrl-C is handled by the parent (which terminates the workers), and
    SIGTERM kills (the parent's SIGTERM handler is inherited through fork)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _finished_row(get: Callable[[], Row], item: Any, failed: Callable[[Any, BaseException], Row]
                  ) -> Row:
    try:
        return get()
    except Exception as exc:  # e.g. BrokenProcessPool, a killed Dask worker
        return failed(item, exc)


def _pool_rows(items: Sequence[T], work: Callable[[T], Row], workers: int,
               failed: Callable[[T, BaseException], Row],
               on_row: Callable[[Row], None]) -> list[T]:
    """Run ``items`` with at most ``workers`` in flight; return the items that were running
    when a worker process died (the pool is then given up), else []."""
    ex = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)
    todo = list(reversed(items))
    pending: dict = {}
    try:
        while todo or pending:
            while todo and len(pending) < workers:
                item = todo.pop()
                pending[ex.submit(work, item)] = item
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                item = pending.pop(fut)
                if isinstance(fut.exception(), BrokenProcessPool):
                    return [item, *pending.values(), *reversed(todo)]
                on_row(_finished_row(fut.result, item, failed))
        return []
    except KeyboardInterrupt:
        for proc in list(getattr(ex, "_processes", {}).values()):  # do not wait for them
            proc.terminate()
        raise
    finally:
        ex.shutdown(wait=False, cancel_futures=True)


def _local(items: list[T], work: Callable[[T], Row], workers: int,
           failed: Callable[[T, BaseException], Row], on_row: Callable[[Row], None]) -> None:
    if workers == 1:  # in-process: no pickling, easy debugging
        for item in items:
            on_row(work(item))
        return
    todo = list(items)
    while todo:
        left = _pool_rows(todo, work, workers, failed, on_row)
        if not left:
            return
        suspects, todo = left[:workers], left[workers:]
        for item in suspects:
            if _pool_rows([item], work, 1, failed, on_row):
                on_row(failed(item, BrokenProcessPool("the worker process died running this job")))


def _dask(items: list[T], work: Callable[[T], Row], scheduler: str, workers: int,
          failed: Callable[[T, BaseException], Row], on_row: Callable[[Row], None]) -> None:
    from dask.distributed import Client, LocalCluster, as_completed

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
        raise InputError(f"cannot connect to Dask scheduler '{scheduler}': {exc}") from None
    try:
        futs = {client.submit(work, it, pure=False): it for it in items}
        for fut in as_completed(list(futs)):
            on_row(_finished_row(fut.result, futs[fut], failed))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _term_as_interrupt():
    """SIGTERM -> KeyboardInterrupt while running (main thread only); returns the old handler."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        raise KeyboardInterrupt

    return signal.signal(signal.SIGTERM, handler)


def run_pool(items: Iterable[T], work: Callable[[T], Row],
             failed: Callable[[T, BaseException], Row], workers: int = 1,
             scheduler: str | None = None,
             on_row: Callable[[Row], None] | None = None) -> PoolRun:
    """Run ``work`` on every item; each finished row goes to ``on_row`` at once."""
    items = list(items)
    if workers < 1:
        raise InputError(f"--workers must be >= 1, got {workers}")
    rows: list[Row] = []

    def collect(row: Row) -> None:
        rows.append(row)
        if on_row is not None:
            on_row(row)

    t0 = time.perf_counter()
    interrupted = False
    restore = _term_as_interrupt()
    backend = f"dask:{scheduler}" if scheduler else f"processes:{workers}"
    try:
        if scheduler:
            _dask(items, work, scheduler, workers, failed, collect)
        else:
            _local(items, work, workers, failed, collect)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if restore is not None:
            signal.signal(signal.SIGTERM, restore)
    return PoolRun(rows, interrupted, backend, time.perf_counter() - t0)
