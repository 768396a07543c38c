"""A posture put on the ground in balance: pitch the whole robot over its feet, then lower it.

Point feet give a biped a support line, not an area: held rigid by joint PD it is an inverted
pendulum about that line, so it stands only with its centre of mass (CoM) above it. Bolt's
SRDF ``standing`` posture has its CoM 19 mm behind its feet. :func:`pitch_over_support`
rotates the robot rigidly about the horizontal y axis through the centroid of its foot
spheres' centres (the joints unchanged) until the CoM is above that centroid (unless the CoM
is well inside the feet's extent along x already, as a quadruped's); a sphere touches
a level ground straight below its centre whatever its orientation, so this is balance on the
ground. :func:`lower_to_ground` then translates the base so the lowest contact point is at
``ground_z``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin


def _base_pose(q: np.ndarray) -> pin.SE3:
    x, y, z, w = (float(c) for c in q[3:7])
    return pin.SE3(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix(), q[:3].copy())


def _with_base(q: np.ndarray, pose: pin.SE3) -> np.ndarray:
    out = np.array(q, dtype=float)
    quat = pin.Quaternion(pose.rotation)
    out[:3] = pose.translation
    out[3:7] = [quat.x, quat.y, quat.z, quat.w]
    return out


def rotate_about(q: np.ndarray, axis_point: np.ndarray, rot: np.ndarray) -> np.ndarray:
    """q with the whole robot rotated by ``rot`` (world) about ``axis_point`` [m]."""
    pose = _base_pose(q)
    c = np.asarray(axis_point, dtype=float)
    return _with_base(q, pin.SE3(rot @ pose.rotation, c + rot @ (pose.translation - c)))


def pitch_over_support(model: pin.Model, q: np.ndarray,
                       centres: Callable[[np.ndarray], np.ndarray],
                       margin: float = 0.01) -> np.ndarray:
    """q pitched about the world y axis through the centroid of ``centres(q)`` (n x 3 world
    points [m]) so that the CoM is above it in x. Exact in one rotation (a rigid rotation
    about an axis through the centroid keeps the centroid). Unchanged when the CoM is already
    inside the feet's x range by ``margin`` [m] or more (e.g. a quadruped: pitching would
    lift feet)."""
    data = model.createData()
    pts = np.asarray(centres(q), dtype=float)
    c = pts.mean(axis=0)
    com = pin.centerOfMass(model, data, q)
    if pts[:, 0].min() + margin <= com[0] <= pts[:, 0].max() - margin:
        return np.array(q, dtype=float)
    d = com - c
    phi = float(np.arctan2(-d[0], d[2]))
    rot = np.array([[np.cos(phi), 0.0, np.sin(phi)], [0.0, 1.0, 0.0],
                    [-np.sin(phi), 0.0, np.cos(phi)]])
    return rotate_about(q, c, rot)


def lower_to_ground(q: np.ndarray, lowest_z: float, ground_z: float) -> np.ndarray:
    """q translated vertically so a point now at ``lowest_z`` [m] is at ``ground_z`` [m]."""
    out = np.array(q, dtype=float)
    out[2] += float(ground_z) - float(lowest_z)
    return out


__all__ = ["lower_to_ground", "pitch_over_support", "rotate_about"]
