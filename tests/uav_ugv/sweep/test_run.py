"""Monte Carlo sweep: sampling, statistics, CSV journal, CLI errors; real-sim runs, local/Dask."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tests.conftest import assert_one_line_error
from uav_ugv.errors import ScenarioError
from uav_ugv.sweep.report import CsvJournal, read_csv, summarise, within_tolerance
from uav_ugv.sweep.run import RESULT_COLUMNS
from uav_ugv.sweep.space import FaultSpace, LevelSpec, SamplingConfig, sample_specs


# ---------------------------------------------------------------- fault levels and sampling
def test_level_spec_parse():
    assert LevelSpec.parse("0.1") == LevelSpec("fixed", (0.1,))
    assert LevelSpec.parse("0:0.3") == LevelSpec("uniform", (0.0, 0.3))
    assert LevelSpec.parse("0,0.25,0.5") == LevelSpec("choice", (0.0, 0.25, 0.5))
    for bad in ("abc", "0.3:0", "1:2:3", "", "nan", "0,,1"):
        with pytest.raises(ScenarioError):
            LevelSpec.parse(bad)


def test_fault_space_parse_and_validate():
    fs = FaultSpace.parse({"delay": "0:0.3", "loss": None}, "loss=0,0.5 rover-turns=0.2")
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
    assert all(0 <= s.rover_speed <= 1.0 and abs(s.rover_yaw_rate) <= 0.2 for s in specs)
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
                                    "scenarios_with_failures": 40, "nonfinite_commands": 0,
                                    "nonfinite_inputs": 0}
    assert s["min_clearance_m"] == 0.0
    assert [g["delay_s"] for g in s["by_delay"]] == pytest.approx([0.0, 0.1, 0.2])
    assert sum(g["n"] for g in s["by_delay"]) == 41
    assert sum(g["n"] for g in s["by_loss"]) == 41 and len(s["by_loss"]) == 6  # binned
    assert s["within_tolerance"] == sum(within_tolerance(r) for r in rows)
    assert s["error_messages"] == ["ScenarioError: bad"]
    assert "by_noise" not in s and "by_wind" not in s  # only varying faults get a table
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
    (["--max-range", "nan"], "max-range"), (["--seed=-1"], "seed"), (["--workers", "0"], "workers"),
    (["--min-success", "2"], "min-success"), (["--max-speed", "-1"], "max-speed"),
])
def test_cli_bad_flags(uav_cli, tmp_path, args, contains):
    res = uav_cli("sweep", *args, "--out", tmp_path / "o")
    assert_one_line_error(res, 2, contains)
    assert not (tmp_path / "o").exists()


def test_cli_bad_scheduler(uav_cli, tmp_path):
    # (an unreachable tcp:// address gives the same one-line error after the 5 s connect timeout)
    res = uav_cli("sweep", "--n", "1", "--scheduler", "garbage", "--out", tmp_path / "o")
    assert_one_line_error(res, 2, "scheduler")
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------- with the real docking sim
def _near_spec(index=0, duration=8.0, **fault_kw):
    """A close start (LMPC only, docks in ~4 s of simulated time)."""
    from uav_ugv.sweep.space import ScenarioSpec
    from uav_ugv.world.faults import FaultConfig

    return ScenarioSpec(index, (0.3, 0.5, -1.0), (0.0, 0.0, 0.2), 0.4, 0.0, duration,
                        FaultConfig(**fault_kw))


@pytest.mark.slow
def test_run_one_real_sim_row_matches_simulate():
    from uav_ugv.sim import simulate
    from uav_ugv.sweep.run import run_one
    from uav_ugv.world.scenarios import custom

    spec = _near_spec(delay_s=0.1, loss_prob=0.2, seed=3)
    row = run_one(spec)
    assert row["status"] == "docked" and row["docked"] is True and row["error"] == ""
    ref = simulate(custom(spec.quad_start, spec.rover_start, spec.rover_speed,
                          spec.rover_yaw_rate, spec.duration_s), None, spec.faults).summary()
    # same run: equal up to the dense QP solves' last bits (SIMD paths on the buffers' alignment)
    assert row["dock_time_s"] == pytest.approx(ref["dock_time_s"], abs=1e-9)
    assert [row["final_ex"], row["final_ey"], row["final_ez"]] == pytest.approx(
        ref["final_position_error"], rel=1e-9, abs=1e-12)
    assert row["final_error_m"] == pytest.approx(np.linalg.norm(ref["final_position_error"]))
    assert row["packets_lost"] == ref["faults"]["packets_lost"] > 0
    assert row["lmpc_count"] == ref["lmpc_solve_ms"]["count"] > 0
    assert row["delay_s"] == 0.1 and row["loss_prob"] == 0.2 and row["fault_seed"] == 3
    assert within_tolerance(row)


def test_run_one_records_a_scenario_that_raises():
    from uav_ugv.sweep.run import run_one
    from uav_ugv.sweep.space import ScenarioSpec

    bad = ScenarioSpec(5, (0.0, 0.0, 0.5), (0.0, 0.0, 0.0), 0.5, 0.0, 5.0)  # quad underground
    row = run_one(bad)
    assert row["status"] == "error" and row["docked"] is False
    assert row["error"].startswith("ScenarioError") and "\n" not in row["error"]
    assert row["index"] == 5 and row["solver_failures"] == 0


def test_failing_solvers_never_reach_the_vehicle(monkeypatch):
    """NMPC raising / returning NaN and LMPC returning NaN / failing: commands stay finite and
    inside the bounds, and every injected failure is counted."""
    import casadi as ca

    from uav_ugv.control import lmpc, nmpc
    from uav_ugv.sim import simulate
    from uav_ugv.vehicles.params import QuadParams
    from uav_ugv.world.scenarios import custom

    injected = {"nmpc": 0, "lmpc": 0}

    class FlakyNlp:
        def __init__(self, real):
            self.real, self.calls = real, 0

        def __call__(self, **kw):
            self.calls += 1
            if self.calls % 3 == 0:
                injected["nmpc"] += 1
                raise RuntimeError("injected NLP failure")
            sol = self.real(**kw)
            if self.calls % 3 == 2:
                injected["nmpc"] += 1
                sol = dict(sol, x=ca.DM.nan(sol["x"].shape[0], 1))
            return sol

        def stats(self):
            return self.real.stats()

    build = nmpc.Nmpc._build

    def flaky_build(self):
        build(self)
        self._solver = FlakyNlp(self._solver)

    solve = lmpc.Lmpc.solve
    calls = {"n": 0}

    def flaky_solve(self, *a, **kw):
        sol = solve(self, *a, **kw)
        calls["n"] += 1
        if calls["n"] % 4 == 0:  # a lying solver: "solved" but NaN
            injected["lmpc"] += 1
            sol.u = np.full_like(sol.u, np.nan)
        elif calls["n"] % 4 == 1 and calls["n"] > 1:
            injected["lmpc"] += 1
            sol.ok, sol.status = False, "MAX_ITER_REACHED"
        return sol

    monkeypatch.setattr(nmpc.Nmpc, "_build", flaky_build)
    monkeypatch.setattr(lmpc.Lmpc, "solve", flaky_solve)
    from uav_ugv.control.governor import GovernorConfig
    from uav_ugv.control.nmpc import NmpcConfig
    from uav_ugv.sim import SimConfig

    # NLP faults; no wall-time limit, so that only the injected failures count (on a loaded
    # machine a solve may outlast the trigger period, a failure the governor rightly reports)
    nc = NmpcConfig(solver="ipopt", solver_options={"ipopt.max_wall_time": 60.0})
    cfg = SimConfig(governor=GovernorConfig(nmpc=nc))
    res = simulate(custom((0.0, 0.0, -1.5), (4.0, 0.0, 0.0), 0.3, 0.0, 3.0), cfg)
    qp = QuadParams.from_urdf()
    assert np.all(np.isfinite(res.quad_input)) and np.all(np.isfinite(res.quad_state))
    assert np.all(res.quad_input >= qp.u_min() - 1e-12)
    assert np.all(res.quad_input <= qp.u_max() + 1e-12)
    assert injected["nmpc"] >= 4 and injected["lmpc"] >= 20
    assert res.solver_failures["nmpc"] == injected["nmpc"]
    assert res.solver_failures["lmpc"] == injected["lmpc"]
    s = res.summary()
    assert s["solver_failures"] == injected["nmpc"] + injected["lmpc"]


@pytest.mark.slow
def test_sweep_interrupted_keeps_finished_rows():
    from uav_ugv.sweep.run import run_sweep

    seen = []

    def on_row(row):
        seen.append(row)
        if len(seen) == 2:
            raise KeyboardInterrupt  # Ctrl-C while the third scenario would start

    res = run_sweep([_near_spec(i, duration=1.0) for i in range(5)], workers=1, on_row=on_row)
    assert res.interrupted and len(res.rows) == 2 and [r["index"] for r in res.rows] == [0, 1]


@pytest.mark.slow
def test_sweep_on_dask_local_cluster():
    from dask.distributed import LocalCluster

    from uav_ugv.sweep.run import run_sweep

    specs = [_near_spec(0, duration=1.0), _near_spec(1, duration=1.0, loss_prob=0.3)]
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        res = run_sweep(specs, scheduler=cluster.scheduler_address)
    assert not res.interrupted and res.backend.startswith("dask:")
    assert sorted(r["index"] for r in res.rows) == [0, 1]
    assert all(r["status"] == "not_docked" and r["error"] == "" for r in res.rows)  # 1 s: too short
    assert all(r["lmpc_count"] == 51 for r in res.rows)


def test_cli_sweep_end_to_end_processes(uav_cli, tmp_path):
    out = tmp_path / "sweep"
    res = uav_cli("sweep", "--n", "3", "--workers", "2", "--max-range", "1.5", "--duration",
                  "8", "--delay", "0,0.1", "--out", out, "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    for key in ("n", "docked", "success_rate", "final_error_p95_m", "solver_failures"):
        assert key in s
    assert s["n"] == 3 and s["errors"] == 0 and s["backend"] == "processes:2"
    rows = read_csv(out / "results.csv")
    assert [r["index"] for r in rows] == [0, 1, 2]
    assert s["docked"] == sum(r["docked"] for r in rows)
    assert len({r["worker"] for r in rows}) >= 1
    assert {r["delay_s"] for r in rows} <= {0.0, 0.1}
    assert json.loads((out / "summary.json").read_text())["n"] == 3
    md = (out / "summary.md").read_text()
    assert f"docked {s['docked']}/3" in md and "| neighbour delay [s] |" in md
    assert not (out / "success_vs_noise.png").exists()  # noise did not vary
    for name in ("success_vs_delay.png", "success_vs_loss.png", "specs.json"):
        assert (out / name).stat().st_size > 0
    assert not (out / "results.partial.csv").exists()
    assert res.stderr == ""  # no progress bar when stderr is not a terminal


def test_progress_bar_only_on_a_terminal():
    import io

    from uav_ugv.sweep.run import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    quiet = io.StringIO()
    p = Progress(4, stream=quiet)
    p.update({"docked": True, "status": "docked"})
    p.close()
    assert quiet.getvalue() == ""
    tty = Tty()
    p = Progress(4, stream=tty)
    for row in ({"docked": True, "status": "docked"}, {"docked": False, "status": "error"}):
        p.update(row)
    p.close()
    frames = tty.getvalue().split("\r")[1:]
    assert frames[0].startswith("[" + "#" * 7 + " ") and " 1/4 docked 1 errors 0" in frames[0]
    assert " 2/4 docked 1 errors 1" in frames[1] and tty.getvalue().endswith("\n")


@pytest.mark.slow
def test_worker_crash_is_isolated_and_recorded(monkeypatch):
    """A scenario that kills its worker process (e.g. a segfault in a solver) becomes an error
    row; the scenarios that shared the pool with it are re-run and recorded normally."""
    import multiprocessing
    import os

    import uav_ugv.sim  # noqa: F401 - imported once here, inherited by the forked workers
    import uav_ugv.sweep.run as sweep

    if multiprocessing.get_start_method() != "fork":
        pytest.skip("the crash injection needs fork-started workers (Linux default)")
    real = sweep.simulate_spec

    def crashy(spec):
        if spec.index == 2:
            os._exit(3)
        return real(spec)

    monkeypatch.setattr(sweep, "simulate_spec", crashy)
    res = sweep.run_sweep([_near_spec(i, duration=0.2) for i in range(5)], workers=2)
    rows = {r["index"]: r for r in res.rows}
    assert sorted(rows) == list(range(5))
    assert rows[2]["status"] == "error" and "worker process died" in rows[2]["error"]
    assert all(rows[i]["status"] == "not_docked" for i in (0, 1, 3, 4))  # 0.2 s: too short


def test_cli_interrupted_sweep_keeps_finished_rows(tmp_path):
    """Ctrl-C (SIGINT; SIGTERM is handled the same way) after two finished rows."""
    import signal
    import subprocess
    import sys
    import time

    out = tmp_path / "sweep"
    proc = subprocess.Popen(
        [sys.executable, "-m", "uav_ugv", "sweep", "--n", "40", "--workers", "2",
         "--max-range", "1.5", "--duration", "4", "--out", str(out), "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    journal = out / "results.partial.csv"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        if journal.exists() and len(journal.read_text().splitlines()) >= 3:  # header + 2 rows
            break
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert stderr.strip().splitlines() == ["uav-ugv sweep: interrupted; kept the finished rows"]
    s = json.loads(stdout)
    assert s["interrupted"] is True and s["n_planned"] == 40 and 2 <= s["n"] < 40
    rows = read_csv(out / "results.csv")
    assert len(rows) == s["n"] and all(r["status"] != "error" for r in rows)
    assert not journal.exists()
