"""Task rows of the whole-body QP on a :class:`~aslb_coop.wbc.split_terms.SplitRobot`."""

from __future__ import annotations

import numpy as np

from aslb_coop.wbc.qp import Task
from aslb_coop.wbc.split_terms import SplitRobot


def posture_com_orientation(robot: SplitRobot, joints: list[str], targets: np.ndarray,
                            w_com: float = 10.0) -> list[Task]:
    """Acceleration targets [rad/s^2, m/s^2] for every joint of ``joints`` (posture), the CoM
    (3, weight ``w_com``) and the base's angular acceleration (3): ``targets`` has
    ``len(joints) + 6`` entries. Full rank in the lumped ddq: the QP's certificate tasks."""
    lo = robot.layout
    out = []
    for j, r in zip(joints, targets, strict=False):
        k, d = robot.lumped_dof(j)
        out.append(Task(lo.agent_rows(k, np.eye(lo.agent_nv[k])[d]), np.array([r]), 1.0))
    Jc, drift, _, _ = robot.com()
    out.append(Task(Jc, targets[-6:-3] - drift, w_com))
    out.append(Task(lo.agent_rows(0, np.eye(lo.agent_nv[0])[3:6]), targets[-3:], 1.0))
    return out


__all__ = ["posture_com_orientation"]
