"""Touchdown docking end to end: the JSON keys, steady wind, terrain, and bad inputs."""

from __future__ import annotations

import json
import math

import pytest

from tests.conftest import assert_one_line_error
from uav_ugv.errors import ScenarioError
from uav_ugv.vehicles.params import QuadParams
from uav_ugv.world.faults import FaultConfig, fault_rngs
from uav_ugv.world.wind import WindGust, check_wind_holdable

QP = QuadParams.from_urdf()


def _hold(fx=0.0, fy=0.0, fz=0.0, gust=0.0):
    check_wind_holdable(FaultConfig(wind_steady=(fx, fy, fz), wind_n=gust), QP.mass, QP.g,
                        QP.f_max, QP.tilt_max)


def test_wind_holdable_closed_form():
    _hold(5.0)  # |T| = sqrt(9.81^2 + 25) = 11.01 N, tilt atan(5 / 9.81) = 0.47 rad
    _hold(0.0, -4.0, gust=1.0)
    with pytest.raises(ScenarioError, match="thrust"):
        _hold(0.0, 0.0, 2.5)  # pushing down: 12.31 N
    with pytest.raises(ScenarioError, match="tilt"):
        _hold(6.5, 0.0, -2.0)  # |T| = 10.53 N but tilt 0.73 rad
    with pytest.raises(ScenarioError):
        _hold(5.0, gust=1.0)  # worst case 12.01 N


def test_steady_wind_is_added_to_the_gusts():
    f = FaultConfig(wind_n=1.0, wind_steady=(3.0, -1.0, 0.0), seed=2)
    g = FaultConfig(wind_n=1.0, seed=2)
    w, w0 = WindGust(f, fault_rngs(2)["wind"]), WindGust(g, fault_rngs(2)["wind"])
    for t in (0.0, 1.3, 7.7):
        assert w.force(t) - w0.force(t) == pytest.approx([3.0, -1.0, 0.0])
    with pytest.raises(ScenarioError):
        FaultConfig(wind_steady=(1.0, math.nan, 0.0))
    assert not FaultConfig(wind_steady=(0.1, 0, 0)).nominal
    assert not FaultConfig(terrain="rough:0.01:1").nominal and FaultConfig().nominal


def test_cli_dock_touchdown_json(uav_cli):
    res = uav_cli("dock", "--scenario", "proximity", "--duration", "12", "--json")
    assert res.returncode == 0, res.stderr
    s = json.loads(res.stdout)
    td = s["touchdown"]
    assert set(td) == {"time_s", "vertical_speed_mps", "horizontal_speed_mps", "impulse_ns",
                       "peak_force_n"}
    assert s["docked"] and not s["slid_off"] and s["go_arounds"] == 0
    assert 0 <= td["vertical_speed_mps"] <= 0.3 and td["horizontal_speed_mps"] <= 0.2
    assert td["time_s"] <= s["dock_time_s"] and s["resting_time_s"] >= 1.0
    assert 0 < s["penetration_max_m"] < 0.005 and s["min_clearance_m"] >= 0
    assert math.hypot(*s["final_position_error"][:2]) <= 0.02
    assert s["disturbance_estimate_rms_error_n"] < 0.1
    for key in ("dock_time_s", "nmpc_solve_ms", "lmpc_solve_ms"):
        assert key in s


@pytest.mark.parametrize("args,needle", [
    (("--terrain", "rough:0.03"), "terrain"),
    (("--terrain", "rough:-0.03:1"), "amplitude"),
    (("--terrain", "hills"), "terrain"),
    (("--wind-steady", "9,0,0"), "wind"),
    (("--wind-steady=5,0,0", "--wind", "2"), "wind"),
    (("--wind-steady", "1,2"), "wind-steady"),
])
def test_cli_dock_bad_inputs_exit_2(uav_cli, tmp_path, args, needle):
    res = uav_cli("dock", *args, "--out", tmp_path / "x")
    assert_one_line_error(res, 2, needle)
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("args,needle", [
    (("--terrain", "flat,rough:1:1"), "amplitude"),
    (("--wind-steady", "-1"), "wind-steady"),
    (("--wind-steady", "4:9"), "wind"),
    (("--wind-steady", "5", "--wind", "2"), "wind"),
])
def test_cli_sweep_bad_inputs_exit_2(uav_cli, tmp_path, args, needle):
    res = uav_cli("sweep", "--n", "1", *args, "--out", tmp_path / "x")
    assert_one_line_error(res, 2, needle)
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_sweep_with_wind_and_terrain_on_a_dask_local_cluster():
    from dask.distributed import LocalCluster

    from uav_ugv.sweep.run import run_sweep
    from uav_ugv.sweep.space import FaultSpace, SamplingConfig, sample_specs

    space = FaultSpace.parse({"wind-steady": "2", "terrain": "rough:0.02:1"})
    specs = sample_specs(2, 3, space, SamplingConfig(duration_s=1.0))
    assert all(math.hypot(*s.faults.wind_steady) == pytest.approx(2.0) for s in specs)
    assert specs[0].faults.wind_steady != specs[1].faults.wind_steady  # random directions
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                      dashboard_address=None) as cluster:
        res = run_sweep(specs, scheduler=cluster.scheduler_address)
    assert res.backend.startswith("dask:") and len(res.rows) == 2
    for r in res.rows:
        assert r["error"] == "" and r["terrain"] == "rough:0.02:1"
        assert r["wind_steady_n"] == pytest.approx(2.0) and r["go_arounds"] == 0
        assert r["penetration_max_m"] == 0.0 and not r["slid_off"]
