"""The walking Monte Carlo: seeded specs, rows that never raise, rates per factor, the CLI."""

from __future__ import annotations

import csv
import json

import pytest

from aslb_coop.control.walk_sweep import (
    COLUMNS,
    WalkSpec,
    fall_reasons,
    run_walk,
    sample_walk_specs,
    summarise_walks,
)
from aslb_coop.engines.terrain import parse_terrain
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


def test_terrain_and_motors_are_columns_and_rough_ground_is_seeded_per_run():
    a = sample_walk_specs(4, 3, "bolt", terrain="rough:0.01", motors=(1, 0.05, 0.02, 0.8))
    seeds = [parse_terrain(s.terrain).seed for s in a]
    assert seeds == [s.seed for s in a] and len(set(seeds)) == 4
    assert all(s.motor_delay == 1 and s.friction_coulomb == 0.05 and s.friction_viscous == 0.02
               and s.friction_compensation == 0.8 and s.motors for s in a)
    fixed = sample_walk_specs(3, 3, "bolt", terrain="rough:0.01:9")
    assert {s.terrain for s in fixed} == {"rough:0.01:9"} and not fixed[0].motors
    assert {s.terrain for s in sample_walk_specs(2, 0, "bolt", terrain="slope:-5")} == \
        {"slope:-5"}
    assert set(COLUMNS) >= {"terrain", "motor_delay", "friction_coulomb", "friction_viscous",
                            "friction_compensation"}


def test_the_trunk_path_is_a_column_and_changes_only_the_gait():
    from argparse import Namespace

    from aslb_coop.cli.walk_closed import gait_options
    from aslb_coop.control.gait import GaitConfig
    from aslb_coop.control.trunk_path import STEP_GAIN

    on = sample_walk_specs(3, 0, "bolt", trunk_path=True)
    off = sample_walk_specs(3, 0, "bolt")
    assert all(s.trunk_path for s in on) and not any(s.trunk_path for s in off)
    assert [s.vx for s in on] == [s.vx for s in off] and "trunk_path" in COLUMNS
    g = gait_options(Namespace(trunk_path=True), GaitConfig())
    assert g.gains.w_velocity == 10.0 and g.speed_gain == STEP_GAIN
    assert g.u_ref == GaitConfig().u_ref and g.width == GaitConfig().width
    assert gait_options(Namespace(trunk_path=None), GaitConfig()) == GaitConfig()


def test_a_run_on_a_terrain_reaches_the_engine():
    """The spec's terrain is the engine's: a 10 cm step up 5 cm ahead of a robot told nothing
    trips it (its swing foot hits the step's face), flat ground does not."""
    from aslb_coop.control.walk_sweep import walk_robot

    flat = walk_robot("bolt", "mujoco", 0.7, (0.1, 0.0, 0.0), steps=6)
    wall = walk_robot("bolt", "mujoco", 0.7, (0.1, 0.0, 0.0), terrain="step:0.1@0.05", steps=6)
    assert not flat.fell and wall.fell


def test_fall_reasons_are_counted_by_kind():
    rows = [{"status": "ok", "fell": True, "fall_reason": "link 'x' on the ground (-1.0 mm)"},
            {"status": "ok", "fell": True, "fall_reason": "base height 0.2 m"},
            {"status": "ok", "fell": True, "fall_reason": "base height 0.1 m"},
            {"status": "ok", "fell": False, "fall_reason": ""}, {"status": "error"}]
    assert fall_reasons(rows) == {"link": 1, "base height": 2, "error": 1}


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
    (["--terrain", "slope"], "--terrain"), (["--friction", "0.1"], "--friction"),
    (["--motor-delay", "-1"], "motor delay"), (["--friction-compensation", "2"], "compensation"),
])
def test_cli_bad_input_writes_nothing(aslb_cli, tmp_path, args, contains):
    out = tmp_path / "ws"
    res = aslb_cli("walk-sweep", *args, "--n", "1", "--out", out)
    assert_one_line_error(res, 2, contains)
    assert not out.exists()
