"""The walking Monte Carlo: seeded specs, rows that never raise, rates per factor, the CLI."""

from __future__ import annotations

import csv
import json

import pytest

from aslb_coop.control.walk_sweep import (
    COLUMNS,
    WalkSpec,
    run_walk,
    sample_walk_specs,
    summarise_walks,
)
from aslb_coop.errors import InputError
from tests.conftest import assert_one_line_error


def test_specs_are_seeded_and_inside_their_ranges():
    a = sample_walk_specs(30, 4, "bolt", push_max=0.2, speed=(0.05, 0.15), ground_mu=(0.4, 1.0))
    assert a == sample_walk_specs(30, 4, "bolt", push_max=0.2, speed=(0.05, 0.15),
                                  ground_mu=(0.4, 1.0))
    assert a != sample_walk_specs(30, 5, "bolt", push_max=0.2)
    assert all(0.05 <= s.vx <= 0.15 and 0 <= s.push_per_kg <= 0.2 and 0.4 <= s.ground_mu <= 1.0
               and -180 <= s.push_dir_deg <= 180 for s in a)
    assert len({s.seed for s in a}) == 30 and [s.index for s in a] == list(range(30))
    assert all(s.push_per_kg == 0.0 for s in sample_walk_specs(5, 4, "bolt"))


@pytest.mark.parametrize("kw", [{"n": 0}, {"push_max": -0.1}, {"mass_error": 0.6},
                                {"sensors": "perfect"}, {"push_max": float("nan")}])
def test_bad_sweep_inputs_are_refused(kw):
    args = {"n": 3, "seed": 0, "robot": "bolt"} | kw
    with pytest.raises(InputError):
        sample_walk_specs(**args)


def test_a_run_walks_and_a_bad_run_is_an_error_row_not_an_exception():
    spec = sample_walk_specs(1, 0, "bolt", steps=4, speed=(0.1, 0.1), sensors="ideal")[0]
    row = run_walk(spec)
    assert row["status"] == "ok" and row["steps_completed"] == 4 and not row["fell"]
    assert abs(row["v_forward"] - 0.1) < 0.03 and set(COLUMNS) >= set(row) - {"estimator"}
    bad = run_walk(WalkSpec(**{**spec.to_row(), "robot": "no_such_robot"}))
    assert bad["status"] == "error" and bad["success"] is False and bad["error"]


def test_success_rates_per_factor():
    rows = [{"status": "ok", "success": s, "fell": not s, "push_per_kg": p, "vx": 0.1,
             "ground_mu": 0.7, "estimator_velocity_rms": 0.01}
            for p, s in [(0.0, True), (0.0, True), (0.2, True), (0.2, False)]]
    out = summarise_walks(rows)
    assert out["success"] == 3 and out["success_rate"] == 0.75 and out["falls"] == 1
    assert out["by_push_per_kg"] == [{"push_per_kg": 0.0, "n": 2, "success_rate": 1.0},
                                     {"push_per_kg": 0.2, "n": 2, "success_rate": 0.5}]
    assert "by_vx" not in out  # a factor that does not vary has no table


@pytest.mark.slow
def test_cli_writes_rows_summary_and_plots(aslb_cli, tmp_path):
    out = tmp_path / "ws"
    res = aslb_cli("walk-sweep", "--robot", "bolt", "--n", "2", "--steps", "4", "--push", "0.1",
                   "--sensors", "ideal", "--out", out, "--json")
    assert res.returncode == 0, res.stderr
    summary = json.loads(res.stdout)
    with open(out / "results.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == summary["n"] == 2 and summary["robot"] == "bolt"
    assert summary["success"] == sum(r["success"] == "true" for r in rows)
    assert (out / "success_vs_push_per_kg.png").is_file()
    assert not (out / "results.partial.csv").exists()


@pytest.mark.parametrize("args,contains", [
    (["--push", "-1"], "push"), (["--speed", "0.2:0.1"], "--speed"),
    (["--robot", "talos"], "point feet only"), (["--workers", "0"], "--workers"),
])
def test_cli_bad_input_writes_nothing(aslb_cli, tmp_path, args, contains):
    out = tmp_path / "ws"
    res = aslb_cli("walk-sweep", *args, "--n", "1", "--out", out)
    assert_one_line_error(res, 2, contains)
    assert not out.exists()
