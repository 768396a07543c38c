"""Terrain under the rover and the platform pose it gives (suspension-free rover).

``--terrain flat`` or ``--terrain rough:AMPLITUDE:WAVELENGTH`` [m]: the ground height above
z = 0 (NED: the ground surface is z = -height) is a seeded sum of plane waves
    height(x, y) = sum_i a_i sin(k_i . (x, y) + phi_i),   sum_i a_i = AMPLITUDE,
with the first wave at exactly WAVELENGTH and the others at 1/1.6 and 1/2.6 of it, random
directions and phases, so |height| <= AMPLITUDE.

The rover rests on the ends of its tracks (URDF frames ``track_*``, body x = +-a, y = +-b/2)
without suspension: its body origin is at the mean height of the four contact points and its
pitch / roll are those of the least-squares plane through them,
    pitch = asin((h_front - h_rear) / (2 a)),  roll = asin((h_left - h_right) / b)
(FRD: pitch up and right side down positive; averages of the two sides), heading psi from the
planar model (61).  The platform is rigidly on the body at ``dock_height`` above its origin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uav_ugv.errors import ScenarioError
from uav_ugv.vehicles.contact import PlatformState
from uav_ugv.vehicles.models import rot_zyx
from uav_ugv.vehicles.params import URDF_DIR, read_frame_origin
from uav_ugv.world.faults import predict_rover


@dataclass(frozen=True)
class Terrain:
    """Sum of plane waves: amplitudes [m] (n,), wave vectors [rad/m] (n, 2), phases [rad]."""

    amplitude: np.ndarray
    wavevector: np.ndarray
    phase: np.ndarray
    spec: str = "flat"

    def height(self, xy: np.ndarray) -> np.ndarray:
        """Ground height above z = 0 [m] at points ``xy`` (..., 2)."""
        xy = np.asarray(xy, float)
        if self.amplitude.size == 0:
            return np.zeros(xy.shape[:-1])
        arg = xy @ self.wavevector.T + self.phase
        return np.sin(arg) @ self.amplitude

    @property
    def flat(self) -> bool:
        return self.amplitude.size == 0 or not np.any(self.amplitude)


FLAT = Terrain(np.zeros(0), np.zeros((0, 2)), np.zeros(0), "flat")


def sinusoid(amplitude: float, wavelength: float, direction: float = 0.0,
             phase: float = 0.0) -> Terrain:
    """One plane wave of ``amplitude`` [m] and ``wavelength`` [m] along ``direction`` [rad]."""
    k = 2 * math.pi / wavelength
    return Terrain(np.array([amplitude]), k * np.array([[math.cos(direction),
                                                         math.sin(direction)]]),
                   np.array([phase]), f"sine:{amplitude:g}:{wavelength:g}")


def parse_terrain(spec: str, seed: int = 0) -> Terrain:
    """``flat`` or ``rough:AMPLITUDE:WAVELENGTH`` (seeded); one-line ScenarioError if bad."""
    s = str(spec).strip()
    if s == "flat":
        return FLAT
    parts = s.split(":")
    if len(parts) != 3 or parts[0] != "rough":
        raise ScenarioError(f"malformed terrain '{spec}': expected flat or "
                            "rough:AMPLITUDE:WAVELENGTH (metres)")
    try:
        amp, wl = float(parts[1]), float(parts[2])
    except ValueError:
        raise ScenarioError(f"malformed terrain '{spec}': amplitude and wavelength must be "
                            "numbers") from None
    if not (math.isfinite(amp) and amp >= 0):
        raise ScenarioError(f"terrain amplitude must be finite and >= 0, got {parts[1]}")
    if not (math.isfinite(wl) and wl > 0):
        raise ScenarioError(f"terrain wavelength must be finite and > 0, got {parts[2]}")
    if amp > 0.2:
        raise ScenarioError(f"terrain amplitude must be <= 0.2 m, got {amp:g}")
    if amp == 0:
        return FLAT
    rng = np.random.default_rng([int(seed), 7331])
    weights = np.array([0.6, 0.25, 0.15])
    k = 2 * math.pi / wl * np.array([1.0, 1.6, 2.6])
    ang = rng.uniform(0.0, 2 * math.pi, 3)
    return Terrain(amp * weights, k[:, None] * np.column_stack([np.cos(ang), np.sin(ang)]),
                   rng.uniform(0.0, 2 * math.pi, 3), s)


def track_points(urdf=None) -> np.ndarray:
    """Body (x, y) [m] of the four track ends (fr, fl, rr, rl) from the rover URDF."""
    path = urdf or URDF_DIR / "rover.urdf"
    return np.array([read_frame_origin(path, f"track_{n}")[:2] for n in ("fr", "fl", "rr", "rl")])


def rover_pose(terrain: Terrain, x_r: np.ndarray,
               tracks: np.ndarray) -> tuple[float, float, float]:
    """(origin height above z = 0 [m], roll, pitch [rad]) of the rover on ``terrain``."""
    if terrain.flat:
        return 0.0, 0.0, 0.0
    c, s = math.cos(x_r[2]), math.sin(x_r[2])
    pts = x_r[:2] + tracks @ np.array([[c, s], [-s, c]])
    h = terrain.height(pts)  # fr, fl, rr, rl
    a = 0.5 * (tracks[0, 0] - tracks[2, 0])
    b = tracks[0, 1] - tracks[1, 1]
    pitch = math.asin(np.clip((h[0] + h[1] - h[2] - h[3]) / (4 * a), -1, 1))
    roll = math.asin(np.clip((h[1] + h[3] - h[0] - h[2]) / (2 * b), -1, 1))
    return float(np.mean(h)), roll, pitch


def platform_pose(terrain: Terrain, x_r: np.ndarray, tracks: np.ndarray,
                  dock_height: float) -> tuple[np.ndarray, np.ndarray]:
    """Pad centre [m] (NED) and rotation platform -> world of the rover state ``x_r``."""
    h, roll, pitch = rover_pose(terrain, x_r, tracks)
    rot = rot_zyx(np.array([roll, pitch, x_r[2]]))
    return np.array([x_r[0], x_r[1], -h]) + rot @ np.array([0.0, 0.0, -dock_height]), rot


def platform_state(terrain: Terrain, x_r: np.ndarray, tracks: np.ndarray,
                   dock_height: float, eps: float = 1e-3) -> PlatformState:
    """Pose and velocity of the platform; velocities by central differences along the rover's
    arc (constant vx, wz) over +-``eps`` [s]."""
    p, rot = platform_pose(terrain, x_r, tracks, dock_height)
    if terrain.flat:
        v = np.array([x_r[3] * math.cos(x_r[2]), x_r[3] * math.sin(x_r[2]), 0.0])
        return PlatformState(p, rot, v, np.array([0.0, 0.0, x_r[4]]))
    pp, rp = platform_pose(terrain, predict_rover(x_r, eps), tracks, dock_height)
    pm, rm = platform_pose(terrain, predict_rover(x_r, -eps), tracks, dock_height)
    wx = (rp - rm) / (2 * eps) @ rot.T
    w = np.array([0.5 * (wx[2, 1] - wx[1, 2]), 0.5 * (wx[0, 2] - wx[2, 0]),
                  0.5 * (wx[1, 0] - wx[0, 1])])
    return PlatformState(p, rot, (pp - pm) / (2 * eps), w)
