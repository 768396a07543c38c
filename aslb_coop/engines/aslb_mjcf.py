"""The ASLB in MuJoCo: ``urdf/aslb.urdf`` through :mod:`.mjcf` with its 5R loops and feet.

The foot spheres are centred on the foot frames (the contact points c of the Pinocchio model);
the ground plane sits one foot radius below ``ground_z``, so that a resting foot point is at
``z = ground_z`` as in the Pinocchio simulator (up to the contact penetration, ~0.1 mm).
"""

from __future__ import annotations

from dataclasses import replace

from aslb_coop.aslb_params import ACTIVE_INDICES, LEGS, LOOP_CLOSURES, foot_frame, joint_names
from aslb_coop.engines.mjcf import MjcfSettings, PointFoot, mjcf_from_urdf
from aslb_coop.robots import resolve_urdf

#: Radius of the foot spheres [m]: small, so that rolling moves the contact point little.
FOOT_RADIUS = 0.002


def aslb_actuated() -> list[str]:
    """Actuated joints in torque order (right theta0, theta1, theta3, then left)."""
    return [joint_names(leg)[i] for leg in LEGS for i in ACTIVE_INDICES]


def aslb_feet(radius: float = FOOT_RADIUS) -> list[PointFoot]:
    """One sphere per foot frame, named after the leg."""
    return [PointFoot(leg, foot_frame(leg), radius) for leg in LEGS]


def aslb_mjcf(mu: float = 0.7, h: float = 1e-3, ground_z: float = 0.0,
              foot_radius: float = FOOT_RADIUS, settings: MjcfSettings | None = None) -> str:
    """MJCF text of the ASLB: friction ``mu`` [-], time step ``h`` [s], ground at ``ground_z``
    [m]; other physics options from ``settings``."""
    s = replace(settings or MjcfSettings(), mu=float(mu), h=float(h),
                ground_z=float(ground_z) - float(foot_radius))
    closures = [(lc.frame_a, lc.frame_b) for lc in LOOP_CLOSURES]
    text = resolve_urdf("aslb").read_text()
    return mjcf_from_urdf(text, closures, aslb_feet(foot_radius), aslb_actuated(), s)
