"""Monte Carlo sweep: sampling, statistics, CSV journal, CLI errors; real-sim runs, local/Dask."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import assert_one_line_error

from uav_ugv.exceptions import ScenarioError
from uav_ugv.sweep import RESULT_COLUMNS
from uav_ugv.sweep_report import CsvJournal, read_csv, summarise, within_tolerance
from uav_ugv.sweep_space import FaultSpace, LevelSpec, SamplingConfig, sample_specs


# ---------------------------------------------------------------- fault levels and sampling
def test_level_spec_parse():
    assert LevelSpec.parse("0.1") == LevelSpec("fixed", (0.1,))
    assert LevelSpec.parse("0:0.3") == LevelSpec("uniform", (0.0, 0.3))
    assert LevelSpec.parse("0,0.25,0.5") == LevelSpec("choice", (0.0, 0.25, 0.5))
    for bad in ("abc", "0.3:0", "1:2:3", "", "nan", "0,,1"):
        with pytest.raises(ScenarioError):
            LevelSpec.parse(bad)


def test_fault_space_parse_and_validate():
    fs = FaultSpace.parse({"delay": "0:0.3", "loss": None}, "loss=0,0.5 rover-turn=0.2")
    assert fs.describe() == {"delay_s": "0:0.3", "loss_prob": "0,0.5", "rover_yaw_rate": "0.2"}
    for items, text in (({"loss": "0:1"}, None), ({"delay": "-1"}, None), ({}, "gravity=3"),
                        ({}, "delay"), ({}, "seed=3")):
        with pytest.raises(ScenarioError):
            FaultSpace.parse(items, text)


def test_sample_specs_ranges_and_reproducibility():
    fs = FaultSpace.parse({"delay": "0,0.1,0.2,0.3", "loss": "0:0.5", "wind": "1"})
    specs = sample_specs(300, 7, fs)
    d = np.array([s.start_distance_m for s in specs])
    assert d.max() <= 20.0 + 1e-9 and d.min() >= 1.0 - 1e-9  # at least the 1 m altitude
    assert np.quantile(d, 0.9) > 12  # spread over the whole disc, not only close starts
    assert all(0 <= s.rover_speed <= 1.0 and abs(s.rover_yaw_rate) <= 0.05 for s in specs)
    assert all(1.0 <= -s.quad_start[2] <= 4.0 for s in specs)
    assert {s.faults.delay_s for s in specs} == {0.0, 0.1, 0.2, 0.3}
    loss = np.array([s.faults.loss_prob for s in specs])
    assert loss.min() >= 0 and loss.max() < 0.5 and abs(loss.mean() - 0.25) < 0.05
    assert all(s.faults.wind_n == 1.0 for s in specs)
    assert len({s.faults.seed for s in specs}) == 300
    headings = np.array([s.rover_start[2] for s in specs])
    assert headings.min() < -2.5 and headings.max() > 2.5
    # deterministic, and the first k specs do not depend on n
    assert sample_specs(300, 7, fs) == specs
    assert sample_specs(10, 7, fs) == specs[:10]
    assert sample_specs(10, 8, fs) != specs[:10]
    # the time budget grows with the distance, and a fixed duration is honoured
    cfg = SamplingConfig()
    assert all(s.duration_s == pytest.approx(cfg.duration_for(s.start_distance_m)) for s in specs)
    fixed = sample_specs(3, 0, cfg=SamplingConfig(duration_s=12.0))
    assert {s.duration_s for s in fixed} == {12.0}
    with pytest.raises(ScenarioError):
        sample_specs(0, 0)


# ---------------------------------------------------------------- statistics and CSV
def _row(i, docked, err, delay=0.0, loss=0.0, fails=0, status=None):
    spec = sample_specs(i + 1, 0)[i]
    row = spec.to_row() | {c: math.nan for c in RESULT_COLUMNS}
    row.update(status=status or ("docked" if docked else "not_docked"), docked=docked,
               dock_time_s=10.0 + i if docked else math.nan, final_ex=err[0], final_ey=err[1],
               final_ez=err[2], final_error_m=float(np.linalg.norm(err)), min_clearance_m=0.01 * i,
               nmpc_failures=fails, lmpc_failures=1, solver_failures=fails + 1,
               nonfinite_commands=0, delay_s=delay, loss_prob=loss, wall_time_s=1.0, error="")
    return row


def test_summarise_matches_numpy(tmp_path):
    rng = np.random.default_rng(0)
    rows = [_row(i, bool(i % 4), rng.normal(0, 0.01, 3), delay=0.1 * (i % 3), loss=0.5 * i / 40,
                 fails=i % 2) for i in range(40)]
    err = _row(40, False, [math.nan] * 3, status="error")
    err.update(error="ScenarioError: bad", solver_failures=0, nmpc_failures=0, lmpc_failures=0)
    rows.append(err)
    s = summarise(rows, n_planned=50)
    ran = rows[:40]
    assert (s["n"], s["n_planned"], s["errors"]) == (41, 50, 1)
    assert s["docked"] == 30 and s["success_rate"] == pytest.approx(30 / 41)
    fe = [r["final_error_m"] for r in ran]
    assert s["final_error_p95_m"] == pytest.approx(np.percentile(fe, 95))
    assert s["dock_time_s"]["p50"] == pytest.approx(
        np.median([r["dock_time_s"] for r in ran if r["docked"]]))
    assert s["solver_failures"] == {"nmpc": 20, "lmpc": 40, "total": 60,
                                    "scenarios_with_failures": 40, "nonfinite_commands": 0}
    assert s["min_clearance_m"] == 0.0
    assert [g["delay_s"] for g in s["by_delay"]] == pytest.approx([0.0, 0.1, 0.2])
    assert sum(g["n"] for g in s["by_delay"]) == 41
    assert sum(g["n"] for g in s["by_loss"]) == 41 and len(s["by_loss"]) == 6  # binned
    assert s["within_tolerance"] == sum(within_tolerance(r) for r in rows)
    assert s["error_messages"] == ["ScenarioError: bad"]
    json.dumps(s, allow_nan=False)  # strict JSON: no NaN anywhere

    # journal round trip, row by row (what an interrupted sweep leaves behind)
    j = CsvJournal(tmp_path / "r.csv")
    for r in rows[:5]:
        j.write(r)
    back = read_csv(tmp_path / "r.csv")  # readable while still open
    j.close()
    assert len(back) == 5
    assert [b["index"] for b in back] == [r["index"] for r in rows[:5]]
    assert back[1]["docked"] is True and back[0]["docked"] is False
    assert back[2]["final_ex"] == rows[2]["final_ex"]
    assert math.isnan(back[0]["dock_time_s"])


# ---------------------------------------------------------------- CLI errors
@pytest.mark.parametrize("args,contains", [
    (["--n", "0"], "--n"), (["--loss", "1.5"], "loss"), (["--delay", "abc"], "delay"),
    (["--faults", "gravity=1"], "unknown fault"), (["--duration", "-1"], "duration"),
    (["--max-range", "nan"], "max-range"),
])
def test_cli_bad_flags(uav_cli, tmp_path, args, contains):
    res = uav_cli("sweep", *args, "--out", tmp_path / "o")
    assert_one_line_error(res, 2, contains)
    assert not (tmp_path / "o").exists()


def test_cli_unreachable_scheduler(uav_cli, tmp_path):
    res = uav_cli("sweep", "--n", "1", "--scheduler", "tcp://127.0.0.1:9", "--out", tmp_path / "o")
    assert_one_line_error(res, 2, "scheduler")
    assert not (tmp_path / "o").exists()
