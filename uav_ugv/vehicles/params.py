"""Physical parameters of the quadcopter and the rover, read from their URDFs (paper Sec. 7).

Conventions: world frame NED (z DOWN, ground plane z = 0), body frames FRD (x forward, y right,
z down), as in eq. (60)-(61).  The URDF inertials are the single source of truth: ``from_urdf``
parses them with ``xml.etree`` (independently of Pinocchio, which the tests compare against).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import numpy as np

from uav_ugv.errors import ScenarioError

G = 9.81  #: gravity [m/s^2], along +z (down)
URDF_DIR = Path(__file__).resolve().parents[2] / "urdf"


@dataclass(frozen=True)
class RigidInertial:
    """Mass [kg], CoM [m] in the body frame, rotational inertia about the CoM [kg m^2]."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray


def read_inertial(urdf: str | Path, link: str = "base_link") -> RigidInertial:
    """Inertial of ``link`` from a URDF file (``<inertial>`` with origin rpy = 0 required)."""
    path = Path(urdf)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise ScenarioError(f"cannot read URDF {path}: {err}") from None
    for el in root.iter("link"):
        if el.get("name") != link:
            continue
        ine = el.find("inertial")
        if ine is None:
            break
        mass = float(cast(Any, ine.find("mass")).get("value"))  # missing: AttributeError
        org = ine.find("origin")
        com = np.zeros(3)
        if org is not None:
            com = np.array([float(v) for v in org.get("xyz", "0 0 0").split()])
            if any(abs(float(v)) > 0 for v in org.get("rpy", "0 0 0").split()):
                raise ScenarioError(f"{path}: rotated inertial frames are not supported")
        i = cast(ET.Element, ine.find("inertia"))
        g = {k: float(i.get(k, 0.0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        inertia = np.array([[g["ixx"], g["ixy"], g["ixz"]],
                            [g["ixy"], g["iyy"], g["iyz"]],
                            [g["ixz"], g["iyz"], g["izz"]]])
        return RigidInertial(mass, com, inertia)
    raise ScenarioError(f"{path}: link '{link}' with an <inertial> not found")


def read_frame_origin(urdf: str | Path, child: str) -> np.ndarray:
    """xyz [m] of the fixed joint whose child link is ``child`` (relative to its parent)."""
    root = ET.parse(Path(urdf)).getroot()
    for j in root.iter("joint"):
        c = j.find("child")
        if c is not None and c.get("link") == child:
            org = cast(ET.Element, j.find("origin"))
            return np.array([float(v) for v in org.get("xyz", "0 0 0").split()])
    raise ScenarioError(f"{urdf}: no joint with child link '{child}'")


@dataclass(frozen=True)
class QuadParams:
    """Quadcopter of eq. (60) and its input/state bounds.

    mass 1.0 kg (hover thrust 9.81 N under the 12 N bound), inertia diag(0.0123, 0.0123, 0.0224)
    kg m^2 (from ``urdf/quadcopter.urdf``).  Bounds: 0 <= f <= f_max [N], |t| <= t_max [N m],
    |roll|, |pitch| <= tilt_max [rad], |v| <= v_max [m/s], |w| <= w_max [rad/s].
    """

    mass: float = 1.0
    inertia: np.ndarray = field(default_factory=lambda: np.diag([0.0123, 0.0123, 0.0224]))
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    g: float = G
    f_max: float = 12.0
    t_max: tuple[float, float, float] = (0.6, 0.6, 0.15)
    tilt_max: float = 0.6
    v_max: float = 5.0
    w_max: float = 4.0

    @property
    def hover_thrust(self) -> float:
        """m g [N]."""
        return self.mass * self.g

    def u_min(self) -> np.ndarray:
        return np.array([0.0, -self.t_max[0], -self.t_max[1], -self.t_max[2]])

    def u_max(self) -> np.ndarray:
        return np.array([self.f_max, *self.t_max])

    @classmethod
    def from_urdf(cls, urdf: str | Path | None = None, **kw: Any) -> QuadParams:
        """Mass and inertia from the quadcopter URDF; bounds from ``kw`` or the defaults."""
        ine = read_inertial(urdf or URDF_DIR / "quadcopter.urdf")
        if ine.mass * G >= cls.f_max:
            raise ScenarioError(f"quad hover thrust {ine.mass * G:.2f} N exceeds the bound")
        return cls(mass=ine.mass, inertia=ine.inertia, com=ine.com, **kw)


@dataclass(frozen=True)
class RoverParams:
    """Rover of eq. (61): m_r = 1 kg, J_r = 0.1 kg m^2 (paper), track width 0.30 m.

    Right wheels at body y = +track/2, left at -track/2 (FRD).  dock_height [m]: platform surface
    above the rover origin (the docking point is ``dock_height`` above it, i.e. z = -0.1).
    """

    mass: float = 1.0
    j_z: float = 0.1
    track_width: float = 0.30
    dock_height: float = 0.10
    f_max: float = 5.0

    @classmethod
    def from_urdf(cls, urdf: str | Path | None = None) -> RoverParams:
        """m_r, J_r (izz), track width (contact frames) and dock height from the rover URDF."""
        path = Path(urdf or URDF_DIR / "rover.urdf")
        ine = read_inertial(path)
        right = read_frame_origin(path, "right_contact")
        left = read_frame_origin(path, "left_contact")
        dock = read_frame_origin(path, "dock")
        return cls(mass=ine.mass, j_z=float(ine.inertia[2, 2]),
                   track_width=float(right[1] - left[1]), dock_height=float(-dock[2]))


def read_box(urdf: str | Path, link: str) -> np.ndarray:
    """Size [m] (3,) of the ``<collision><box>`` of ``link``."""
    root = ET.parse(Path(urdf)).getroot()
    for el in root.iter("link"):
        box = el.find("collision/geometry/box") if el.get("name") == link else None
        if box is not None:
            return np.array([float(v) for v in box.get("size", "0 0 0").split()])
    raise ScenarioError(f"{urdf}: link '{link}' has no collision box")


@dataclass(frozen=True)
class ContactParams:
    """Landing gear on the platform: a unilateral compliant contact with Coulomb friction.

    Per foot: normal spring k_n [N/m] and damper c_n [N s/m] (force only while pressing,
    never pulling), tangential (stick) spring k_t [N/m] and damper c_t [N s/m] limited by
    mu times the normal force (slip).  ``feet`` (4, 3) [m]: the skid points in the quad body
    frame; ``half_size`` (2,) [m]: half length and width of the platform's top surface;
    ``substep`` [s]: integration step while in or near contact; ``near`` [m]: height below which
    the contact integrator is used; ``penetration_tol`` [m]: deeper than this is a hard landing
    (the gear compresses ~0.1 mm at rest and ~1 mm at a 0.3 m/s touchdown).
    """

    k_n: float = 2.0e4
    c_n: float = 100.0
    k_t: float = 1.0e4
    c_t: float = 60.0
    mu: float = 0.8
    feet: np.ndarray = field(default_factory=lambda: np.array(
        [[0.1, 0.1, 0.0], [0.1, -0.1, 0.0], [-0.1, -0.1, 0.0], [-0.1, 0.1, 0.0]]))
    half_size: tuple[float, float] = (0.25, 0.20)
    substep: float = 1e-3
    near: float = 0.05
    penetration_tol: float = 0.005

    @classmethod
    def from_urdf(cls, quad_urdf: str | Path | None = None, rover_urdf: str | Path | None = None,
                  **kw: Any) -> ContactParams:
        """Feet from the quad's ``skid_*`` frames, platform size from the rover's ``platform``."""
        q = Path(quad_urdf or URDF_DIR / "quadcopter.urdf")
        r = Path(rover_urdf or URDF_DIR / "rover.urdf")
        feet = np.array([read_frame_origin(q, f"skid_{n}") for n in ("fr", "fl", "rl", "rr")])
        size = read_box(r, "platform")
        return cls(feet=feet, half_size=(0.5 * float(size[0]), 0.5 * float(size[1])), **kw)
