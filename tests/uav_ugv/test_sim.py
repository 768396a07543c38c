"""End-to-end docking: both paper scenarios, the approach constraint, solver-failure handling,
the ``uav-ugv dock`` CLI (files, JSON, exit codes)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import assert_one_line_error
from uav_ugv.control import lmpc, rti
from uav_ugv.control.governor import GovernorConfig
from uav_ugv.landing.final_approach import LandingConfig
from uav_ugv.results import REQUIRED, read_npz
from uav_ugv.sim import SimConfig, simulate
from uav_ugv.world.faults import FaultConfig
from uav_ugv.world.scenarios import make_scenario


def _check_docked(res):
    s = res.summary()
    assert s["docked"], s
    ex, ey, ez = s["final_position_error"]
    assert abs(ex) <= 0.02 and abs(ey) <= 0.02 and abs(ez) <= 0.01
    assert s["min_clearance_m"] >= 0.0  # never below the platform surface
    assert np.all(res.quad_input[:, 0] >= 0) and np.all(res.quad_input[:, 0] <= 12.0 + 1e-9)
    assert np.all(np.isfinite(res.quad_input))
    # touchdown: vertical speed relative to the platform bounded by v_td = 0.3 m/s near it
    near = res.clearance < 0.05
    assert np.all(res.quad_state[near, 5] <= lmpc.ApproachConstraint().v_td + 0.05)
    return s


@pytest.mark.slow
def test_proximity_docks_lmpc_only():
    res = simulate(make_scenario("proximity", duration=12.0))
    s = _check_docked(res)
    assert s["switch_time_s"] is None and np.all(res.mode == 1)
    assert s["nmpc_solve_ms"]["count"] == 0


@pytest.mark.slow
def test_noisy_fixes_waive_the_touchdown_hold():
    """5 cm fixes: the filtered offset jitters by ~1 cm, so it never stays inside the 1 cm
    touchdown tolerance for 0.3 s (with the hold the quad goes around and never touches);
    with the hold waived, the quad touches down (here twice: the rest check rejects both
    landings, 1.8-1.9 cm off with a 7 mm std of the mean)."""
    faults = FaultConfig(noise_sigma=0.05, seed=0)
    scen = make_scenario("proximity")
    waived = LandingConfig()
    assert faults.noise_sigma > waived.hold_fix_max
    docked = simulate(scen, SimConfig(governor=GovernorConfig(landing=waived)), faults)
    held = replace(waived, hold_fix_max=1.0)
    around = simulate(scen, SimConfig(governor=GovernorConfig(landing=held)), faults)
    s = docked.summary()
    assert s["touchdown"] is not None and s["min_clearance_m"] >= 0.0
    assert s["penetration_max_m"] < 0.005 and not s["slid_off"] and not s["crashed"]
    assert all(c["verdict"] == "lift-off" for c in s["rest_checks"]) and s["relaunches"] >= 1
    assert around.touchdown is None and around.go_arounds >= 2
    assert around.summary()["min_clearance_m"] > 0.0


@pytest.mark.slow
def test_long_range_docks_with_switch():
    res = simulate(make_scenario("long-range", duration=30.0))
    s = _check_docked(res)
    assert s["switch_time_s"] is not None and s["nmpc_solve_ms"]["count"] > 0
    # one switch NMPC+LMPC -> LMPC, at e <= E_d = 2 m^2
    k = int(np.argmax(res.mode == 1))
    assert np.all(res.mode[:k] == 0) and np.all(res.mode[k:] == 1)
    d = res.quad_state[k, :3] - res.dock_point[k]
    assert d @ d <= 2.0 + 0.05


def test_solver_failures_are_handled(monkeypatch):
    orig_n, orig_l = rti.RtiNmpc.solve, lmpc.Lmpc.solve  # the default NMPC
    calls = {"n": 0, "l": 0}

    def bad_nmpc(self, x_c, x_ref, *a, **k):
        calls["n"] += 1
        sol = orig_n(self, x_c, x_ref, *a, **k)
        if calls["n"] % 3 == 0:  # every third trigger fails
            sol.ok, sol.status = False, "injected"
        return sol

    def bad_lmpc(self, *a, **k):
        calls["l"] += 1
        sol = orig_l(self, *a, **k)
        if calls["l"] % 50 == 0:  # NaN solution now and then
            sol.ok, sol.u = False, np.full(4, np.nan)
        return sol

    monkeypatch.setattr(rti.RtiNmpc, "solve", bad_nmpc)
    monkeypatch.setattr(lmpc.Lmpc, "solve", bad_lmpc)
    res = simulate(make_scenario("long-range", duration=8.0))
    assert np.all(np.isfinite(res.quad_input))
    assert res.solver_failures["nmpc"] >= 1 and res.solver_failures["lmpc"] >= 1
    assert res.summary()["solver_failures"] == (res.solver_failures["nmpc"]
                                                + res.solver_failures["lmpc"])


def test_faults_recorded():
    f = FaultConfig(delay_s=0.1, loss_prob=0.2, noise_sigma=0.0, wind_n=0.5, seed=3)
    res = simulate(make_scenario("proximity", duration=3.0), faults=f)
    s = res.summary()
    assert s["faults"]["delay_s"] == 0.1 and s["faults"]["loss_prob"] == 0.2
    assert s["faults"]["packets_lost"] > 0
    assert np.all(np.isfinite(res.quad_input))


def test_cli_writes_npz_pngs_and_json(uav_cli, tmp_path):
    out = tmp_path / "run"
    res = uav_cli("dock", "--scenario", "proximity", "--duration", "12", "--out", out,
                  "--json", "--delay", "0.02", "--seed", "4")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    for key in ("docked", "dock_time_s", "switch_time_s", "final_position_error",
                "min_clearance_m", "nmpc_solve_ms", "lmpc_solve_ms", "max_thrust_n",
                "solver_failures", "faults"):
        assert key in s
    assert s["docked"] is True and s["faults"]["delay_s"] == 0.02 and s["faults"]["seed"] == 4
    assert set(s["nmpc_solve_ms"]) >= {"median", "max", "total", "count"}
    d = read_npz(out / "dock.npz")
    assert set(REQUIRED) <= set(d)
    k = d["t"].size
    assert d["quad_state"].shape == (k, 12) and d["quad_input"].shape == (k, 4)
    assert d["rover_state"].shape == (k, 5) and d["rover_input"].shape == (k, 2)
    assert d["dock_point"].shape == (k, 3) and d["mode"].shape == (k,)
    assert np.isnan(d["switch_time"]) and str(d["frame"]) == "NED z-down"
    for png in ("states", "inputs", "trajectory", "position_error", "position_error_log",
                "rover"):
        assert (out / f"{png}.png").stat().st_size > 1000
    assert d["nmpc_solve_ms"].size == 0 and not (out / "nmpc_time.png").exists()  # no NMPC ran


def test_cli_not_docked_exits_1(uav_cli):
    res = uav_cli("dock", "--scenario", "long-range", "--duration", "1", "--json")
    assert res.returncode == 1, res.stderr
    assert json.loads(res.stdout)["docked"] is False


@pytest.mark.parametrize("args,needle", [
    (("--quad-start", "1,2"), "quad-start"),
    (("--rover-start", "a,b,c"), "rover-start"),
    (("--duration", "-3"), "duration"),
    (("--scenario", "moon"), "scenario"),
    (("--loss", "1.5"), "loss"),
    (("--duration", "nan"), "duration"),
])
def test_cli_bad_flags_exit_2(uav_cli, tmp_path, args, needle):
    res = uav_cli("dock", *args, "--out", tmp_path / "x")
    assert_one_line_error(res, 2, needle)
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_a_landing_off_the_centre_lifts_off_and_lands_again():
    """5 cm fixes, a random start of the noise sweep (index 9 of seed 0) whose first landings
    the rest check rejects: the quad lifts off, hops and docks on a later touchdown; the
    approach funnel holds before each, and the docking is the last stay's."""
    from uav_ugv.sweep.run import simulate_spec
    from uav_ugv.sweep.space import FaultSpace, sample_specs

    spec = sample_specs(10, 0, FaultSpace.parse({"noise": "0.05"}))[9]
    res = simulate_spec(spec)
    s = _check_docked(res)
    *rejected, kept = s["rest_checks"]
    assert len(rejected) == 2 and all(c["verdict"] == "lift-off" for c in rejected)
    assert kept["verdict"] == "keep"
    k = LandingConfig().k_rest
    assert all(c["offset_m"] + k * c["offset_std_m"] > 0.02 for c in rejected)
    assert kept["offset_m"] + k * kept["offset_std_m"] <= 0.02
    assert s["relaunches"] == s["go_arounds"] == len(rejected)
    assert len(s["touchdowns"]) == len(rejected) + 1
    assert s["outcome"] == "docked" and res.dock_time > s["touchdowns"][-1]["time_s"]
    assert all(td["vertical_speed_mps"] <= 0.3 for td in s["touchdowns"])
    assert s["approach_violation_max_mps"] == 0.0 and not s["slid_off"]
