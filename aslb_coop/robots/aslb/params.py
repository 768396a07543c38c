"""ASLB biped parameters: dimensions, masses, inertias, branches and the loop-closure declaration.

The paper (Sec. 4) gives no numbers; these are a plausible bench-top prototype (legs 0.40 m at
full stretch, ~0.34 m in stance) chosen so that the initial feet of Sec. 6,
r2(0) = [0.01, -0.344, 0.063] (right) and r3(0) = [0.045, -0.344, -0.239] (left) [m, F_B], lie
well inside both workspaces (every point within 9 cm of them is reachable).

Conventions
-----------
* ``F_B`` (the URDF base link frame ``base_link``): x forward, y up, z lateral (pointing to the
  RIGHT: the right foot has the larger z).  Pinocchio's world is z-up with gravity -z, so the
  nominal standing base orientation is ``Rx(+90 deg)`` (body y -> world z, body z -> world -y).
* Leg ``i`` (eq. 10): hip point ``a0`` [F_B]; shoulder revolute ``theta0`` about x at ``a0``; the
  shoulder frame ``F_S = Rx(theta0)`` carries the planar 5R mechanism, which lies in the plane
  ``z_S = d`` (``d = a12_z = a14_z``).  Joint 1 sits at ``a12`` and joint 3 at ``a14`` [F_S]; all
  five 5R axes are ``+z_S``.  Links are along their local x: ``a2, a3`` (chain 1, joint 1 -> v),
  ``a4, a5`` (chain 2, joint 3 -> v), the foot at ``a6`` beyond v on the extension of ``a5``.
  Angles are relative (``theta12 = theta1 + theta2`` is the absolute angle of link a3 in F_S;
  ``theta34 = theta3 + theta4`` that of link a5); zero angle = link pointing forward (+x).
* Both legs use the same planar geometry; only the lateral entries (``a0_z``, ``d``) change sign.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

LEGS: tuple[str, str] = ("right", "left")


@dataclass(frozen=True)
class LinkInertial:
    """Mass [kg], centre of mass [m, link frame] and rotational inertia at the CoM [kg m^2]."""

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float]  # principal moments (ixx, iyy, izz), axes = link frame

    def matrix(self) -> np.ndarray:
        """3x3 rotational inertia at the CoM [kg m^2]."""
        return np.diag(self.inertia)


def rod(mass: float, length: float, radius: float = 0.008) -> LinkInertial:
    """Solid cylinder along local x from 0 to ``length`` [m]: CoM at its middle."""
    ixx = 0.5 * mass * radius**2
    iyy = mass * (3.0 * radius**2 + length**2) / 12.0
    return LinkInertial(mass, (0.5 * length, 0.0, 0.0), (ixx, iyy, iyy))


def box(mass: float, sx: float, sy: float, sz: float,
        com: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> LinkInertial:
    """Solid box of sides ``sx, sy, sz`` [m] centred at ``com``."""
    return LinkInertial(mass, com, (mass * (sy**2 + sz**2) / 12.0, mass * (sx**2 + sz**2) / 12.0,
                                    mass * (sx**2 + sy**2) / 12.0))


@dataclass(frozen=True)
class Branch:
    """Inverse-kinematics branch of one leg (eq. 11-20), all signs explicit.

    ``knee``: sign of theta4 (chain 2, joint 3 -> foot); ``elbow``: sign of theta2 (chain 1);
    ``hip``: sign of the in-plane foot height y_S (-1: foot below the shoulder axis, eq. 11).
    """

    knee: int = 1
    elbow: int = -1
    hip: int = -1


@dataclass(frozen=True)
class LegGeometry:
    """One leg's geometry [m] (see the module docstring for frames)."""

    name: str
    a0: tuple[float, float, float]   # hip (theta0 axis point) in F_B
    a12: tuple[float, float, float]  # joint 1 in F_S
    a14: tuple[float, float, float]  # joint 3 in F_S
    a2: float
    a3: float
    a4: float
    a5: float
    a6: float
    #: 5R assembly mode: sign of cross(u12, u34)_z at the closure point v (passive_angles root).
    assembly: int = 1
    branch: Branch = field(default_factory=Branch)

    @property
    def a56(self) -> float:
        """Joint 4 -> foot distance a5 + a6 [m]."""
        return self.a5 + self.a6

    @property
    def d(self) -> float:
        """Lateral offset of the 5R plane in F_S [m] (= a14_z = a12_z)."""
        return self.a14[2]


@dataclass(frozen=True)
class LoopClosure:
    """One loop closure of the tree URDF: two frames that must coincide (point contact).

    ``directions`` are the constrained axes of ``frame_a`` (the in-plane ones: the out-of-plane
    one is implied by the parallel revolute axes and would be redundant).
    """

    leg: str
    frame_a: str
    frame_b: str
    directions: tuple[str, ...] = ("x", "y")


@dataclass(frozen=True)
class AslbParams:
    """The whole robot: geometry per leg, inertials per link, joint limits."""

    right: LegGeometry
    left: LegGeometry
    body: LinkInertial
    hip: LinkInertial        # theta0 motor housing, rigidly fixed to the body
    shoulder: LinkInertial   # carries the theta1/theta3 motors
    link2: LinkInertial
    link3: LinkInertial
    link4: LinkInertial
    link5: LinkInertial      # a5 + a6, the foot at its end
    theta0_limit: float = 1.2          # [rad]
    theta_active_limit: float = np.pi  # [rad], theta1, theta3
    effort: float = 12.0               # [N m]
    velocity: float = 20.0             # [rad/s]

    def leg(self, leg: str) -> LegGeometry:
        """Geometry of ``leg`` ("right" or "left")."""
        if leg == "right":
            return self.right
        if leg == "left":
            return self.left
        from aslb_coop.errors import InputError

        raise InputError(f"unknown leg '{leg}' (choose 'right' or 'left')")

    @property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        leg = (self.hip.mass + self.shoulder.mass + self.link2.mass + self.link3.mass
               + self.link4.mass + self.link5.mass)
        return self.body.mass + 2.0 * leg


HIP_HALF_WIDTH = 0.12   # |a0_z| [m]
PLANE_OFFSET = 0.03     # |d| [m], outward
HIP_DROP = -0.03        # a0_y [m]
A2, A3, A4, A5, A6 = 0.10, 0.24, 0.17, 0.16, 0.07  # link lengths [m]


def _leg(name: str, side: float) -> LegGeometry:
    return LegGeometry(
        name=name,
        a0=(0.0, HIP_DROP, side * HIP_HALF_WIDTH),
        a12=(0.03, -0.03, side * PLANE_OFFSET),
        a14=(-0.03, -0.03, side * PLANE_OFFSET),
        a2=A2, a3=A3, a4=A4, a5=A5, a6=A6,
    )


PARAMS = AslbParams(
    right=_leg("right", +1.0),
    left=_leg("left", -1.0),
    body=box(2.2, 0.12, 0.10, 0.30),
    hip=box(0.20, 0.05, 0.05, 0.05),
    shoulder=box(0.35, 0.10, 0.06, 0.05, com=(0.0, -0.03, 0.0)),
    link2=rod(0.03, A2),
    link3=rod(0.05, A3),
    link4=rod(0.06, A4),
    link5=rod(0.07, A5 + A6),
)

#: Initial feet of Sec. 6 [m, F_B].
INITIAL_FEET: dict[str, np.ndarray] = {
    "right": np.array([0.01, -0.344, 0.063]),
    "left": np.array([0.045, -0.344, -0.239]),
}

#: Nominal standing height of the base origin above the ground [m] (feet at y_B = -0.344).
NOMINAL_HEIGHT = 0.344

#: Loop closures read by closed_loop.py (one per leg, chain 1 end v1 == chain 2 point v2).
LOOP_CLOSURES: tuple[LoopClosure, ...] = tuple(
    LoopClosure(leg, f"{leg}_v1", f"{leg}_v2") for leg in LEGS
)


def joint_names(leg: str) -> list[str]:
    """URDF joint names of ``leg`` in theta order 0..4."""
    return [f"{leg}_theta{k}" for k in range(5)]


ACTIVE_INDICES = (0, 1, 3)   # theta0, theta1, theta3
PASSIVE_INDICES = (2, 4)     # theta2, theta4


def foot_frame(leg: str) -> str:
    """Frame name of the foot (contact point c) of ``leg``."""
    return f"{leg}_foot"


def nominal_base_rotation() -> np.ndarray:
    """World <- F_B rotation of the standing robot: Rx(+90 deg) (body y -> world z)."""
    return np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def nominal_base_placement(height: float = NOMINAL_HEIGHT):
    """pinocchio.SE3 of F_B in the world for the standing robot (origin ``height`` m above 0)."""
    import pinocchio as pin

    return pin.SE3(nominal_base_rotation(), np.array([0.0, 0.0, height]))
