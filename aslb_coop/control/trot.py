"""A trot's own measures, on the engine's true state of a closed-loop walk: where the four
real feet went (the runner logs the virtual ones, :mod:`.stance_sets`).

:func:`feet_tracks` replays the logged configurations through the robot's kinematics;
:func:`trot_metrics` gives the smallest order margin of the feet over the walk (<= 0: two
feet crossed, :func:`~aslb_coop.control.stance_sets.order_margin`) and the largest horizontal
slip of a real foot while it stays on the ground.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.control.commands import CommandLimits
from aslb_coop.control.heading import yaw_of
from aslb_coop.control.stance_sets import order_margin

#: The command range the trot is measured over (docs/wbc.md, "Trot"): solo12 at 0 to 0.4 m/s
#: forward, +-0.2 m/s lateral, +-0.5 rad/s.
TROT_LIMITS = CommandLimits(forward=0.4, left=0.2, yaw_rate=0.5)

#: a contact point within this height [m] of the ground is on it (slip measure)
ON_GROUND_M = 1e-3


def feet_tracks(robot, q: np.ndarray) -> dict[str, np.ndarray]:
    """Per contact of ``robot`` (a :class:`~aslb_coop.control.split_walk_robot.
    SplitWalkRobot`), its world position (T, 3) [m] at each configuration of q (T, nq)."""
    out: dict[str, list] = {c: [] for c in robot.foot_frame}
    for x in np.asarray(q, dtype=float):
        pin.framesForwardKinematics(robot.model, robot.data, x)
        for c, f in robot.foot_frame.items():
            out[c].append(robot.data.oMf[f].translation.copy())
    return {c: np.asarray(v) for c, v in out.items()}


def max_slip(track: np.ndarray, ground_z: float = 0.0) -> float:
    """The largest horizontal distance [m] a foot's track (T, 3) moves from where it came
    down while it stays within :data:`ON_GROUND_M` of the ground."""
    worst, anchor = 0.0, None
    for p in track:
        if p[2] - ground_z <= ON_GROUND_M:
            anchor = p[:2] if anchor is None else anchor
            worst = max(worst, float(np.linalg.norm(p[:2] - anchor)))
        else:
            anchor = None
    return worst


def trot_metrics(res, robot, ground_z: float = 0.0) -> dict[str, float | bool]:
    """``min_feet_order_margin_m``, ``feet_crossed`` and ``max_real_foot_slip_m`` of the
    walk ``res`` (:class:`~aslb_coop.control.walk_result.ClosedLoopResult`) from its start
    on, each foot of ``robot``."""
    q = np.asarray(res.arrays["q"], dtype=float)
    tracks = feet_tracks(robot, q)
    margin = float("inf")
    for k, x in enumerate(q):
        R = pin.Quaternion(x[6], x[3], x[4], x[5]).toRotationMatrix()
        feet = {c: tr[k] for c, tr in tracks.items()}
        margin = min(margin, order_margin(feet, robot.stance_sets, yaw_of(R)))
    slip = max((max_slip(tr, ground_z) for tr in tracks.values()), default=0.0)
    return {"min_feet_order_margin_m": margin, "feet_crossed": bool(margin <= 0.0),
            "max_real_foot_slip_m": slip}


__all__ = ["ON_GROUND_M", "TROT_LIMITS", "feet_tracks", "max_slip", "trot_metrics"]
