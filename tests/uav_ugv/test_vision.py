"""The downward camera: projection against the closed form, visibility, latency, dropouts,
the camera file, and the fusion filter on a known trajectory."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tests.conftest import assert_one_line_error
from uav_ugv.errors import ScenarioError
from uav_ugv.estimation.camera_fusion import CameraFusion, frame_position, pad_rotation
from uav_ugv.estimation.vision import (
    Camera,
    CameraConfig,
    Detection,
    camera_points,
    load_camera,
    marker_points,
    project,
    visible,
)
from uav_ugv.vehicles.models import rot_zyx


def test_projection_of_a_level_quad_matches_the_pinhole_closed_form():
    cfg = CameraConfig()
    assert cfg.fx == pytest.approx(320.0)  # 640 px over 90 deg: f = 320 / tan 45 deg
    h, x0, y0 = 0.7, 0.03, -0.02  # quad origin 0.7 m above the pad centre
    corners = marker_points(np.zeros(3), np.eye(3), cfg.marker_size)
    for yaw in (0.0, math.pi / 2):
        pc = camera_points(corners, np.array([x0, y0, -h]), np.array([0.0, 0.0, yaw]),
                           cfg.mount)
        pix = project(pc, cfg)
        depth = h - cfg.mount[2]  # the camera sits 5 cm above the quad origin
        dx, dy = corners[:, 0] - x0, corners[:, 1] - y0
        # yaw 0: image u along world x; yaw 90 deg: body x = world y, body y = -world x
        bx, by = (dx, dy) if yaw == 0.0 else (dy, -dx)
        np.testing.assert_allclose(pix[:, 0], 320.0 + 320.0 * bx / depth, atol=1e-9)
        np.testing.assert_allclose(pix[:, 1], 240.0 + 320.0 * by / depth, atol=1e-9)


def test_visibility_image_range_and_gear():
    cfg = CameraConfig(max_range=1.0, gear_height=0.2, gear_clear_px=100.0)
    pc = np.array([[0.0, 0.0, 0.5],      # centre, in range
                   [0.0, 0.0, 1.5],      # beyond max_range
                   [0.6, 0.0, 0.5],      # u = 320 + 384: outside the image
                   [0.0, 0.0, -0.5],     # behind the camera
                   [0.15, 0.15, 0.5]])   # 96 px off the centre per axis: r = 136 px
    pix = project(np.where(pc[:, 2:] > 0, pc, 1.0), cfg)
    assert visible(pc, pix, cfg, height=1.0).tolist() == [True, False, False, False, True]
    # low: the gear hides the image beyond 100 px from the principal point
    assert visible(pc, pix, cfg, height=0.1).tolist() == [True, False, False, False, False]


def test_camera_rate_latency_noise_and_dropouts():
    cfg = CameraConfig(dropout=0.5)
    cam = Camera(cfg, np.random.default_rng(3))
    dt, got = 0.02, []
    for k in range(1500):  # 30 s
        t = k * dt
        cam.capture(t, np.array([0.0, 0.0, -0.5]), np.zeros(3), np.zeros(3), np.eye(3))
        for det in cam.deliver(t):
            assert t - det.t >= cfg.latency_s - 1e-9 and t - det.t < cfg.latency_s + dt
            got.append(det)
    assert cam.frames == pytest.approx(900, abs=2)  # 30 Hz
    n = len(got)  # binomial(900, 0.5): 450 +- 15; 5 sigma
    assert abs(n - 450) < 75 and n + len(cam.deliver(1e9)) == cam.detections
    exact = project(camera_points(marker_points(np.zeros(3), np.eye(3), cfg.marker_size),
                                  np.array([0.0, 0.0, -0.5]), np.zeros(3), cfg.mount), cfg)
    err = np.concatenate([d.pixels - exact[d.ids] for d in got])
    assert err.std() == pytest.approx(cfg.pixel_noise, rel=0.05)


def test_frame_position_inverts_the_projection():
    cfg = CameraConfig()
    rot_pad = rot_zyx(np.array([0.03, -0.02, 0.4]))
    euler = np.array([0.05, -0.04, 0.3])
    r_true = np.array([0.02, -0.03, 0.35])  # pad centre - quad origin (pad below)
    corners = marker_points(r_true, rot_pad, cfg.marker_size)  # quad at the origin
    pix = project(camera_points(corners, np.zeros(3), euler, cfg.mount), cfg)
    det = Detection(0.0, np.arange(4), pix)
    r, cov = frame_position(det, np.array([0.0, 0.0, 0.3]), euler, rot_pad, cfg, 0.0)
    np.testing.assert_allclose(r, r_true, atol=1e-9)
    assert np.all(np.linalg.eigvalsh(cov) > 0)
    two = Detection(0.0, np.array([0, 2]), pix[[0, 2]])  # a diagonal: still 4 equations
    np.testing.assert_allclose(frame_position(two, r_true + 0.01, euler, rot_pad, cfg, 0.0)[0],
                               r_true, atol=1e-8)


def test_pad_rotation_recovers_the_platform_tilt():
    rot = rot_zyx(np.array([0.05, -0.08, 1.2]))
    h = 0.1
    pad_xy = (rot @ np.array([0.0, 0.0, -h]))[:2]  # the pad's offset from the ground point
    np.testing.assert_allclose(pad_rotation(pad_xy, 1.2, h), rot, atol=1e-12)


def _run_filter(cfg: CameraConfig, bias: np.ndarray, seconds: float = 6.0,
                blind_after: float | None = None, acc_bias: float = 0.0,
                sigma_b: float | None = None):
    """The quad flies a known circle over a static pad 0.6-0.3 m below; the broadcast
    relative estimate carries a 2 cm bias and 5 mm white noise (std ``sigma_b`` [m] told to
    the filter); the known acceleration is off by ``acc_bias`` [m/s^2] in z.  Returns the
    fused and broadcast errors over the last 2 s and the filter."""
    dt = 0.02
    cam = Camera(cfg, np.random.default_rng(1))
    fus = CameraFusion(cfg, dt, sigma_rel=0.02, sigma_rel_v=0.05, sigma_att=0.0)
    rng = np.random.default_rng(2)
    err_f, err_b = [], []
    n = int(seconds / dt)
    for k in range(n):
        t = k * dt
        w = 1.0
        p = np.array([0.05 * math.cos(w * t), 0.05 * math.sin(w * t), -0.6 + 0.05 * t])
        v = np.array([-0.05 * w * math.sin(w * t), 0.05 * w * math.cos(w * t), 0.05])
        a = np.array([-0.05 * w * w * math.cos(w * t), -0.05 * w * w * math.sin(w * t), 0.0])
        euler = np.zeros(3)
        if blind_after is None or t < blind_after:
            cam.capture(t, p, euler, np.zeros(3), np.eye(3))
        r, rv = -p, -v
        r_b = r + bias + 0.005 * rng.standard_normal(3)
        fus.step(t, r_b, rv, -a - [0.0, 0.0, acc_bias], euler, np.eye(3), 0.0, cam.deliver(t),
                 None if sigma_b is None else np.full(3, sigma_b))
        if t >= seconds - 2.0:
            err_f.append(fus.x[:3] - r)
            err_b.append(r_b - r)
    return np.array(err_f), np.array(err_b), fus


@pytest.mark.parametrize("fusion", ["reprojection", "pnp"])
def test_filter_on_a_known_trajectory_with_detections(fusion):
    err_f, err_b, fus = _run_filter(CameraConfig(fusion=fusion), np.array([0.02, -0.02, 0.02]))
    assert fus.aided and fus.updates > 100
    assert np.abs(err_b.mean(axis=0)).min() > 0.015  # the broadcast bias
    rms = np.sqrt((err_f ** 2).mean(axis=0))  # fused: millimetres (depth from the marker's
    assert rms[:2].max() < 2e-3 and rms[2] < 1e-2  # 5-8 px size at 0.6-0.4 m is coarser)
    assert np.all(np.abs(err_f) < 6 * fus.std + 1e-3)  # its covariance is honest
    assert fus.resets == 0  # the 2 cm broadcast bias is no inconsistency


def test_filter_without_detections_is_the_broadcast_estimate():
    err_f, err_b, fus = _run_filter(CameraConfig(max_range=0.1), np.array([0.02, 0.0, 0.0]))
    assert fus.updates == 0 and not fus.aided
    np.testing.assert_allclose(err_f, err_b, atol=1e-15)


def test_dropouts_cost_little_and_a_lost_marker_falls_back_to_the_broadcast():
    err_f, _, fus = _run_filter(CameraConfig(dropout=0.5), np.array([0.02, 0.02, 0.0]))
    rms = np.sqrt((err_f ** 2).mean(axis=0))
    assert fus.aided and rms[:2].max() < 3e-3 and rms[2] < 1.5e-2
    # 80 %: between frames (0.17 s apart on average) the state's std at times reaches the
    # broadcast's and the broadcast bounds it, pulling toward its 2 cm bias; still well under it
    err_f, err_b, fus = _run_filter(CameraConfig(dropout=0.8), np.array([0.02, 0.02, 0.0]))
    rms = np.sqrt((err_f ** 2).mean(axis=0))
    assert fus.aided and fus.bounded > 0 and rms[:2].max() < 1e-2 and rms[2] < 1.5e-2
    err_f, err_b, fus = _run_filter(CameraConfig(), np.array([0.02, 0.02, 0.0]),
                                    blind_after=2.0)  # the marker is lost after 2 s
    assert not fus.aided and fus.updates > 20
    np.testing.assert_allclose(err_f, err_b, atol=1e-15)


def test_a_gap_in_the_frames_is_bounded_by_the_broadcast_estimate():
    """Between frames the aided state is dead-reckoned on the quad's force estimate, off by
    ~1 m/s^2 at 5 cm fixes: over the 1 s before the broadcast takes over it drifted 0.5 m
    (the seed-1 crashes of the 5 cm + camera sweep).  The broadcast bounds it."""
    sigma_b = 0.015
    err_f, err_b, fus = _run_filter(CameraConfig(), np.zeros(3), seconds=3.0, blind_after=1.0,
                                    acc_bias=1.0, sigma_b=sigma_b)
    assert fus.bounded > 0 and fus.resets == 0
    assert np.abs(err_f).max() < 2 * sigma_b  # unbounded: 0.5 * 1 m/s^2 * (1 s)^2
    assert not fus.aided  # the marker stayed lost: after stale_s the broadcast took over
    # with frames the bias of the known acceleration costs little: the camera is still used
    err_f, _, fus = _run_filter(CameraConfig(), np.zeros(3), seconds=3.0, acc_bias=1.0,
                                sigma_b=sigma_b)
    assert fus.aided and np.sqrt((err_f[:, :2] ** 2).mean()) < 3e-3


def test_an_aided_estimate_locked_onto_a_wrong_solution_is_dropped():
    """A broad depth prior (one corner in view on the pad) and a two-corner frame put the
    filter 0.3 m off in depth with a 3 mm std, confirmed by later frames (seed 1, run 17):
    the broadcast, 1.5 cm accurate, disagrees by 20 std and takes over until the next
    frame, which is then linearised at the broadcast prior."""
    cfg = CameraConfig()
    fus = CameraFusion(cfg, 0.02, sigma_rel=0.015, sigma_rel_v=0.03, sigma_att=0.005)
    r_true = np.array([0.01, -0.02, 0.5])
    fus.x = np.concatenate([r_true + [0.0, 0.0, -0.3], np.zeros(3)])
    fus.p = np.diag([0.003 ** 2] * 3 + [0.01 ** 2] * 3)
    fus.aided, fus.last_update = True, 0.0
    fus.step(0.02, r_true, np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3), 0.0, [],
             np.full(3, 0.015))
    assert fus.resets == 1 and not fus.aided
    np.testing.assert_allclose(fus.x[:3], r_true, atol=1e-12)
    # a consistent one, 2 std off, stays aided and is not pulled to the broadcast
    fus = CameraFusion(cfg, 0.02, sigma_rel=0.015, sigma_rel_v=0.03, sigma_att=0.005)
    fus.x = np.concatenate([r_true + [0.0, 0.0, -0.03], np.zeros(3)])
    fus.p = np.diag([0.003 ** 2] * 3 + [0.01 ** 2] * 3)
    fus.aided, fus.last_update = True, 0.0
    fus.step(0.02, r_true, np.zeros(3), np.zeros(3), np.zeros(3), np.eye(3), 0.0, [],
             np.full(3, 0.015))
    assert fus.aided and fus.resets == 0 and fus.bounded == 0
    assert fus.x[2] == pytest.approx(r_true[2] - 0.03)


def test_camera_config_and_file_validation(tmp_path):
    assert load_camera("off") is None and load_camera(None) is None
    assert load_camera("default") == CameraConfig()
    f = tmp_path / "cam.json"
    f.write_text(json.dumps({"dropout": 0.5, "fusion": "pnp"}))
    assert load_camera(str(f)) == CameraConfig(dropout=0.5, fusion="pnp")
    for bad in ({"pixel_noise": -0.5}, {"dropout": 1.0}, {"hfov_deg": 180},
                {"fusion": "magic"}, {"mount": [0, 0]}, {"rate_hz": "fast"}, {"lens": 1}):
        f.write_text(json.dumps(bad))
        with pytest.raises(ScenarioError):
            load_camera(str(f))
    f.write_text("{not json")
    with pytest.raises(ScenarioError, match="not JSON"):
        load_camera(str(f))
    with pytest.raises(ScenarioError, match="cannot read"):
        load_camera(str(tmp_path / "missing.json"))


@pytest.mark.parametrize("content,needle", [
    ("{broken", "not JSON"),
    ('{"pixel_noise": -1}', "pixel_noise"),
    ('{"dropout": 2}', "dropout"),
    ("[1, 2]", "JSON object"),
])
def test_cli_bad_camera_file_exit_2(uav_cli, tmp_path, content, needle):
    f = tmp_path / "cam.json"
    f.write_text(content)
    for cmd in (("dock",), ("sweep", "--n", "1")):
        res = uav_cli(*cmd, "--camera", f, "--out", tmp_path / "x")
        assert_one_line_error(res, 2, needle)
        assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("args,needle", [
    (("--camera", "nowhere.json"), "cannot read"),
    (("--ground-effect", "maybe"), "ground-effect"),
    (("--camera-dropout", "0.5"), "needs --camera"),
    (("--camera", "default", "--camera-dropout", "-0.1"), "dropout"),
    (("--camera", "default", "--camera-fusion", "lidar"), "fusion"),
    (("--noise", "-0.05"), "noise"),
])
def test_cli_bad_setup_flags_exit_2(uav_cli, tmp_path, args, needle):
    res = uav_cli("sweep", "--n", "1", *args, "--out", tmp_path / "x")
    assert_one_line_error(res, 2, needle)
    res = uav_cli("dock", *args, "--out", tmp_path / "x")
    assert_one_line_error(res, 2, needle)


def test_sweep_setup_keys_in_faults_text_and_flags(tmp_path):
    import argparse

    from uav_ugv.cli.setup_flags import parse_setup, split_setup_items
    from uav_ugv.sweep.space import FaultSpace, sample_specs

    text, items = split_setup_items("noise=0.05 camera=default camera-dropout=0.5 "
                                    "ground-effect=on cooperative_rover=on")
    assert text == "noise=0.05" and items["camera-dropout"] == "0.5"
    none = argparse.Namespace(camera=None, camera_dropout=None, camera_fusion="pnp",
                              ground_effect=None, cooperative_rover=None)
    setup = parse_setup(none, items)  # the flag (pnp) joins the --faults items
    assert setup.camera == CameraConfig(dropout=0.5, fusion="pnp")
    assert setup.ground_effect and setup.cooperative_rover
    spec = sample_specs(1, 0, FaultSpace.parse({}, text), setup=setup)[0]
    row = spec.to_row()
    assert (row["camera"], row["camera_dropout"], row["ground_effect"],
            row["cooperative_rover"]) == ("pnp", 0.5, True, True)
    assert spec.faults.noise_sigma == 0.05
