"""The arrays of a walk result (``walk.npz``): reading and checking them, and the world
quantities a replay draws from them.

Format ``aslb-walk/1`` (the ASLB's plan, optionally with ``sim_*`` simulated trajectories) or
``robot-walk/1`` (another robot's closed loop, :mod:`aslb_coop.views.robot_walk_view`).
``q_tree`` is Pinocchio's configuration of urdf/aslb.urdf (free flyer first, z-up world);
``contact_force`` [N] is in F_B, so the world force is ``R_WB f``; ``footholds`` are in the
paper's inertial frame F_I (F_B at t = 0).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.errors import InputError
from coop_common.meshcat.npz_input import check_samples, load_result

WALK_FORMAT = "aslb-walk/1"
WALK_KEYS = {"t": 1, "base_pose": 2, "q_tree": 2, "contact_leg": 1, "contact_force": 2,
             "footholds": 2}


def is_other_robot(z: Any) -> bool:
    """Whether the walk arrays ``z`` are a robot walk (``robot-walk/1``), not the ASLB's."""
    from aslb_coop.views.robot_walk_view import ROBOT_WALK_FORMAT

    return "format" in z and str(z["format"]) == ROBOT_WALK_FORMAT


def load_walk(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of a walk result (the ASLB's or another robot's); InputError otherwise."""
    from aslb_coop.views.robot_walk_view import is_robot_walk, load_robot_walk

    if is_robot_walk(path):
        return load_robot_walk(path)
    z = load_result(path, WALK_FORMAT, WALK_KEYS)
    check_samples(z, path, "t", ("base_pose", "q_tree", "contact_leg", "contact_force"))
    if z["contact_force"].shape[1] != 3 or z["footholds"].shape[-1] != 3:
        raise InputError(f"cannot replay '{path}': contact_force and footholds must be (., 3)")
    if "sim_q_tree" in z and z["sim_q_tree"].ndim != 2:
        raise InputError(f"cannot replay '{path}': 'sim_q_tree' must be (K, nq)")
    return z


def finite_prefix(z: dict[str, np.ndarray]) -> int:
    """Number of leading simulated samples with finite ``sim_q_tree`` (and force, if any):
    a diverged simulation is shown up to its last finite sample, and said so."""
    Q = z["sim_q_tree"]
    ok = np.all(np.isfinite(Q), axis=1)
    F = z.get("sim_contact_force")
    if F is not None and F.shape == (Q.shape[0], 3):
        ok &= np.all(np.isfinite(F), axis=1)
    bad = np.flatnonzero(~ok)
    return int(bad[0]) if bad.size else int(Q.shape[0])


def stance_legs(contact_leg: np.ndarray) -> list[str | None]:
    """'right', 'left' or None per sample from names ('right'/'left'/'none') or numbers.

    Numbers follow the paper's agents (2 = right, 3 = left) or 0 = right, 1 = left;
    anything else (e.g. -1) means no stance foot.
    """
    out: list[str | None] = []
    for v in np.asarray(contact_leg).tolist():
        s = str(v).strip().lower()
        if s.startswith("r") or s in ("0", "2"):
            out.append("right")
        elif s.startswith("l") or s in ("1", "3"):
            out.append("left")
        else:
            out.append(None)
    return out


def world_force(q: np.ndarray, f_body: np.ndarray) -> np.ndarray:
    """R_WB f [N] with R_WB from the free-flyer quaternion [qx, qy, qz, qw] = q[3:7]."""
    import pinocchio as pin

    R = pin.Quaternion(np.asarray(q[3:7], float)).normalized().toRotationMatrix()
    return R @ np.asarray(f_body, float)


def footholds_world(z: dict[str, np.ndarray], ground_z: float | None = None) -> np.ndarray:
    """Footholds (S, 3) from F_I (= F_B at the first sample) to Pinocchio's world [m].

    They are ground contacts, so their height is set to ``ground_z`` (default: what F_I gives);
    this also covers planar plans whose F_I height component is 0.
    """
    import pinocchio as pin

    q0 = z["q_tree"][0]
    R0 = pin.Quaternion(np.asarray(q0[3:7], float)).normalized().toRotationMatrix()
    w = z["footholds"].reshape(-1, 3) @ R0.T + q0[:3]
    if ground_z is not None:
        w[:, 2] = ground_z
    return w


def per_foot_forces(f: np.ndarray, contact_leg: np.ndarray) -> np.ndarray:
    """(K, 3) force on the stance foot named by ``contact_leg`` -> (K, 2, 3) (right, left)."""
    out = np.zeros((f.shape[0], 2, 3))
    for k, leg in enumerate(stance_legs(contact_leg)[: f.shape[0]]):
        if leg is not None:
            out[k, 0 if leg == "right" else 1] = f[k]
    return out


def sim_footholds(z: dict[str, np.ndarray], n: int) -> np.ndarray:
    """World positions [m] of the simulated feet at their touchdowns (``sim_touchdowns``
    sample indices into ``sim_feet`` (K, 2, 3)), the touching foot's; (0, 3) if absent."""
    if "sim_touchdowns" not in z or "sim_feet" not in z or "sim_contact" not in z:
        return np.zeros((0, 3))
    feet, contact = z["sim_feet"], z["sim_contact"]
    out = []
    for k in np.asarray(z["sim_touchdowns"], int):
        if 0 < k < n:
            new = np.flatnonzero(contact[k] & ~contact[k - 1])
            for j in (new if new.size else np.flatnonzero(contact[k])):
                out.append(feet[k, j])
    return np.asarray(out).reshape(-1, 3)


__all__ = ["WALK_FORMAT", "WALK_KEYS", "finite_prefix", "footholds_world", "is_other_robot",
           "load_walk", "per_foot_forces", "sim_footholds", "stance_legs", "world_force"]
