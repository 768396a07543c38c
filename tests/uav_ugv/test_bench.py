"""The docking benchmark, and ``aslb-coop bench``'s docking section calling it in-process."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.bench import docking
from aslb_coop.bench.runner import BenchConfig
from uav_ugv import bench


def test_entry_point_is_the_docking_benchmark():
    assert docking.docking_benchmark() is bench.bench


@pytest.mark.slow
def test_section_tabulates_the_benchmark_run():
    sec = docking.run(BenchConfig(quick=True, nmpc_solvers=["gn-proxqp"]))
    assert sec["source"].startswith("uav_ugv.bench")
    raw = sec["raw"]
    nm, lm = raw["nmpc"]["gn-proxqp"], raw["lmpc"]
    assert 0 < nm["median_ms"] <= nm["max_ms"] and lm["count"] > 0
    (row,) = sec["scenarios"]
    assert row["docked"] and row["nmpc_median_ms"] == nm["median_ms"]
    assert np.allclose(row["paper_over_ours_total"], 13.91 / (nm["total_ms_per_run"] / 1e3))
    assert any("gn-proxqp" in line for line in sec["table"])
