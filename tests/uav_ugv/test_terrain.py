"""Terrain profiles and the rover / platform pose on them (closed forms on a sinusoid)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uav_ugv.errors import ScenarioError
from uav_ugv.vehicles.models import rot_zyx
from uav_ugv.vehicles.params import RoverParams
from uav_ugv.world.terrain import (
    parse_terrain,
    platform_pose,
    platform_state,
    rover_pose,
    sinusoid,
    track_points,
)

TRACKS = track_points()
A_HALF = 0.5 * (TRACKS[0, 0] - TRACKS[2, 0])  # half the track length
B = TRACKS[0, 1] - TRACKS[1, 1]  # track width
AMP, WL = 0.03, 1.0
K = 2 * math.pi / WL


def test_track_geometry_from_the_urdf():
    assert A_HALF == pytest.approx(0.20) and B == pytest.approx(0.30)


@pytest.mark.parametrize("x", [0.0, 0.1, 0.37, 0.81])
def test_pose_on_a_sinusoid_along_the_heading(x):
    ter = sinusoid(AMP, WL)
    h, roll, pitch = rover_pose(ter, np.array([x, 0.4, 0.0, 1.0, 0.0]), TRACKS)
    assert h == pytest.approx(AMP * math.sin(K * x) * math.cos(K * A_HALF), abs=1e-12)
    assert pitch == pytest.approx(math.asin(AMP * math.cos(K * x) * math.sin(K * A_HALF)
                                            / A_HALF), abs=1e-12)
    assert roll == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("x", [0.05, 0.6])
def test_pose_on_a_sinusoid_across_the_heading(x):
    """Heading +y: the right track is at -x (FRD body y right, NED)."""
    ter = sinusoid(AMP, WL)
    h, roll, pitch = rover_pose(ter, np.array([x, 0.0, math.pi / 2, 1.0, 0.0]), TRACKS)
    assert h == pytest.approx(AMP * math.sin(K * x) * math.cos(K * B / 2), abs=1e-12)
    assert roll == pytest.approx(math.asin(AMP * 2 * math.cos(K * x) * math.sin(K * B / 2)
                                           / B), abs=1e-12)
    assert pitch == pytest.approx(0.0, abs=1e-12)


def test_platform_pose_and_velocity_closed_form():
    rp = RoverParams.from_urdf()
    ter = sinusoid(AMP, WL)
    v, x = 0.8, 0.3
    xr = np.array([x, 0.0, 0.0, v, 0.0])
    p, rot = platform_pose(ter, xr, TRACKS, rp.dock_height)
    h, _, pitch = rover_pose(ter, xr, TRACKS)
    assert np.allclose(rot, rot_zyx(np.array([0.0, pitch, 0.0])))
    assert np.allclose(p, [x - rp.dock_height * math.sin(pitch), 0.0,
                           -h - rp.dock_height * math.cos(pitch)])
    st = platform_state(ter, xr, TRACKS, rp.dock_height)
    s = AMP * math.cos(K * x) * math.sin(K * A_HALF) / A_HALF
    pitch_rate = -AMP * K * v * math.sin(K * x) * math.sin(K * A_HALF) / A_HALF / math.sqrt(
        1 - s * s)
    assert st.w == pytest.approx([0.0, pitch_rate, 0.0], abs=1e-5)
    heave_rate = AMP * K * v * math.cos(K * x) * math.cos(K * A_HALF)
    vz = -heave_rate + rp.dock_height * math.sin(pitch) * pitch_rate
    assert st.v[2] == pytest.approx(vz, abs=1e-5)


def test_flat_and_rough_profiles():
    assert parse_terrain("flat").flat and parse_terrain("rough:0:1").flat
    r1, r2 = parse_terrain("rough:0.03:1", 4), parse_terrain("rough:0.03:1", 4)
    pts = np.random.default_rng(0).uniform(-20, 20, (2000, 2))
    assert np.array_equal(r1.height(pts), r2.height(pts))  # seeded
    assert not np.array_equal(r1.height(pts), parse_terrain("rough:0.03:1", 5).height(pts))
    h = r1.height(pts)
    assert np.abs(h).max() <= 0.03 + 1e-12 and h.std() > 0.005
    assert 2 * math.pi / np.linalg.norm(r1.wavevector[0]) == pytest.approx(1.0)


@pytest.mark.parametrize("spec", ["rough", "rough:0.03", "rough:a:1", "bumpy:0.1:1",
                                  "rough:-0.01:1", "rough:0.03:0", "rough:nan:1",
                                  "rough:0.5:1"])
def test_bad_terrain_specs(spec):
    with pytest.raises(ScenarioError):
        parse_terrain(spec)
