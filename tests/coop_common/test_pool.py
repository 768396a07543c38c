"""The shared job runner: every row comes back once, a dead worker costs only its own job."""

from __future__ import annotations

import os

import pytest

from coop_common.errors import InputError
from coop_common.pool import run_pool


def square(k: int) -> dict:
    if k == 3:
        os._exit(1)  # the worker process dies (as in a solver segfault)
    return {"k": k, "value": k * k, "pid": os.getpid()}


def failed(k: int, exc: BaseException) -> dict:
    return {"k": k, "value": None, "error": type(exc).__name__}


def test_rows_streamed_and_a_crash_isolated():
    seen: list[dict] = []
    run = run_pool(range(6), square, failed, workers=2, on_row=seen.append)
    assert seen == run.rows and not run.interrupted and run.backend == "processes:2"
    by_k = {r["k"]: r for r in run.rows}
    assert sorted(by_k) == list(range(6)) and len(run.rows) == 6  # each job exactly once
    assert by_k[3] == {"k": 3, "value": None, "error": "BrokenProcessPool"}
    assert all(by_k[k]["value"] == k * k for k in (0, 1, 2, 4, 5))
    assert {by_k[k]["pid"] for k in (0, 1, 2, 4, 5)} != {os.getpid()}  # in worker processes


def test_in_process_with_one_worker_and_bad_workers():
    run = run_pool([1, 2], square, failed, workers=1)
    assert [r["pid"] for r in run.rows] == [os.getpid()] * 2
    with pytest.raises(InputError, match="--workers must be >= 1"):
        run_pool([1], square, failed, workers=0)
