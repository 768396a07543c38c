"""Ground effect on the quad's thrust near a surface (simulation only; the controllers do not
know it: the force observer sees it as a disturbance).

Cheeseman and Bennett (1955), "The effect of the ground on a helicopter rotor in forward
flight", ARC R&M 3021: a rotor of radius R at height z above the ground gives, at the same
power, T_IGE / T_OGE = 1 / (1 - (R / 4z)^2).  The model is derived from a source image and
holds for z/R >= ~0.5; below ``z_min_ratio`` R the height is clamped (the gain stays at its
value there, 4/3 for 0.5), and above ``z_max_ratio`` R the gain is 1.

Each of the four rotors (``urdf/quadcopter.urdf`` frames ``rotor_*``, 10 inch propellers) takes
the height of its hub above the surface beneath it, the platform's top when it is over the
plate, else the terrain; the thrust is scaled by the mean of the four gains (the differential
moment of a partly covered quad is neglected).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uav_ugv.vehicles.contact import PlatformState
from uav_ugv.vehicles.models import rot_zyx
from uav_ugv.vehicles.params import URDF_DIR, read_frame_origin
from uav_ugv.world.terrain import Terrain


def _rotor_hubs() -> np.ndarray:
    path = URDF_DIR / "quadcopter.urdf"
    return np.array([read_frame_origin(path, f"rotor_{n}") for n in ("fr", "fl", "rl", "rr")])


@dataclass(frozen=True)
class GroundEffect:
    """rotor_radius [m] (10 inch propellers), hubs (4, 3) [m] in the body frame, clamp ratios."""

    rotor_radius: float = 0.127
    hubs: np.ndarray = field(default_factory=_rotor_hubs)
    z_min_ratio: float = 0.5
    z_max_ratio: float = 20.0


def cheeseman_bennett(z: np.ndarray | float, radius: float, z_min_ratio: float = 0.5,
                      z_max_ratio: float = 20.0) -> np.ndarray:
    """T_IGE / T_OGE [-] at rotor height(s) ``z`` [m] (clamped to [z_min_ratio, z_max_ratio] R;
    1 beyond the upper bound)."""
    z = np.asarray(z, float)
    zc = np.maximum(z, z_min_ratio * radius)
    gain = 1.0 / (1.0 - (radius / (4.0 * zc)) ** 2)
    return np.where(z > z_max_ratio * radius, 1.0, gain)


def rotor_heights(x_q: np.ndarray, plat: PlatformState, half_size: tuple[float, float],
                  terrain: Terrain, ge: GroundEffect) -> np.ndarray:
    """Height [m] of each rotor hub above the surface beneath it (plate or terrain)."""
    hubs = np.asarray(x_q[:3], float) + ge.hubs @ rot_zyx(np.asarray(x_q[6:9], float)).T
    local = (hubs - plat.p) @ plat.rot  # platform frame, z down
    over = (np.abs(local[:, 0]) <= half_size[0]) & (np.abs(local[:, 1]) <= half_size[1])
    ground = -np.asarray(terrain.height(hubs[:, :2]), float) - hubs[:, 2]
    plate = -local[:, 2]
    # over the plate and above it: the plate; below its top (beside the rover): the ground
    return np.where(over & (plate > 0), plate, ground)


def thrust_gain(x_q: np.ndarray, plat: PlatformState, half_size: tuple[float, float],
                terrain: Terrain, ge: GroundEffect | None = None) -> float:
    """Mean ground-effect gain [-] of the four rotors of the quad in state ``x_q``."""
    ge = ge or GroundEffect()
    h = rotor_heights(x_q, plat, half_size, terrain, ge)
    return float(np.mean(cheeseman_bennett(h, ge.rotor_radius, ge.z_min_ratio, ge.z_max_ratio)))
