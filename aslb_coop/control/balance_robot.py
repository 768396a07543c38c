"""A profiled robot standing on all its contacts for the balance controller.

:class:`BalanceRobot` splits the robot's URDF (free-flyer root) at its profile's cuts
(:func:`~aslb_coop.core.split.split_model`), and declares its contacts to the whole-body QP as
the engines model them (:func:`~aslb_coop.engines.engine_robot.engine_robot`): a flat sole is a
``surface`` contact at its sole frame (the contact wrench cone, Caron et al. 2015, of the sole
shrunk by a CoP margin), a point foot
the engines' contact point (the bottom of its sphere when standing). :meth:`tasks` are the
balance tasks on :class:`~aslb_coop.wbc.split_terms.SplitRobot`'s rows: CoM, the chest's (or
base's) orientation and the joint posture, each a PD on accelerations with feed-forward.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.core.split import split_model
from aslb_coop.engines.engine_robot import (
    HOOKS,
    EngineRobot,
    add_contact_frames,
    engine_robot,
)
from aslb_coop.errors import InputError
from aslb_coop.wbc.profile import RobotProfile, get_profile
from aslb_coop.wbc.qp import Task
from aslb_coop.wbc.split_terms import SplitRobot
from aslb_coop.wbc.terms import ContactSpec, ModelTerms


@dataclass(frozen=True)
class BalanceGains:
    """PD gains [1/s^2, 1/s] and task weights [-] of the balance tasks."""

    kp_com: float = 400.0
    kd_com: float = 40.0
    w_com: float = 100.0
    kp_ori: float = 400.0
    kd_ori: float = 40.0
    w_ori: float = 10.0
    kp_posture: float = 50.0
    kd_posture: float = 14.0
    w_posture: float = 0.01
    w_base: float = 1.0


@dataclass
class Reference:
    """Targets at one instant: CoM position, velocity, acceleration [m, m/s, m/s^2] (world);
    chest rotation (world <- frame), angular velocity and acceleration [rad/s, rad/s^2]
    (world); joint posture ``q`` (the engines' configuration)."""

    com: np.ndarray
    vcom: np.ndarray
    acom: np.ndarray
    R: np.ndarray
    w: np.ndarray
    dw: np.ndarray
    q: np.ndarray


class BalanceRobot:
    """Split, contacts and balance tasks of a profiled robot (name or profile)."""

    def __init__(self, robot: str | RobotProfile, sole_margin: float = 0.01) -> None:
        prof = get_profile(robot) if isinstance(robot, str) else robot
        if prof.name in HOOKS:
            raise InputError(f"balance: robot '{prof.name}' has its own engine model (closed "
                             "loops); balance takes a robot built from its profile")
        er: EngineRobot = engine_robot(prof)
        self.profile, self.engine_robot, self.name = prof, er, prof.name
        model = pin.Model(er.model)
        if er.soles:   # the QP's CoP stays ``sole_margin`` [m] inside the sole
            specs = [ContactSpec(c.name, c.frame, "surface", c.half_length - sole_margin,
                                 c.half_width - sole_margin) for c in prof.contacts]
        else:
            ids = add_contact_frames(model, er.feet)
            specs = [ContactSpec(c, model.frames[ids[c]].name) for c in er.contacts]
        self.model, self.data = model, model.createData()
        split = split_model(model, list(prof.cuts) if prof.cuts else None)
        self.robot = SplitRobot(split, specs, list(er.actuated))
        self.layout = self.robot.layout
        self.contacts = specs
        self.chest = prof.chest or model.frames[model.getFrameId(er.base)].name
        self.joint_iq = np.array([model.joints[model.getJointId(j)].idx_q
                                  for j in er.actuated])
        self.joint_iv = np.array([model.joints[model.getJointId(j)].idx_v
                                  for j in er.actuated])
        self.mass = float(sum(model.inertias[j].mass for j in range(model.njoints)))
        self.torque_limit = np.asarray(er.torque_limit, dtype=float)

    def measure(self, q: np.ndarray, v: np.ndarray) -> ModelTerms:
        """The QP's terms at (q, v), and the kinematics of :meth:`tasks`."""
        return self.robot.measure(np.asarray(q, float), np.asarray(v, float))

    def com(self) -> tuple[np.ndarray, np.ndarray]:
        """CoM position and velocity [m, m/s] at the last measured state."""
        _, _, c, vc = self.robot.com()
        return c, vc

    def chest_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Chest rotation (world <- frame) and angular velocity [rad/s] (world)."""
        fr = self.robot.frame(self.chest)
        return fr.oMf.rotation.copy(), fr.vel[3:].copy()

    def tasks(self, q: np.ndarray, v: np.ndarray, ref: Reference,
              g: BalanceGains) -> list[Task]:
        """CoM, chest orientation, base orientation (weak, to the reference posture's) and
        posture tasks at the last measured state (q, v)."""
        lo = self.layout
        Jc, drift, c, vc = self.robot.com()
        a_com = ref.acom + g.kp_com * (ref.com - c) + g.kd_com * (ref.vcom - vc)
        tasks = [Task(Jc, a_com - drift, g.w_com)]
        fr = self.robot.frame(self.chest)
        e = pin.log3(ref.R @ fr.oMf.rotation.T)
        dw = ref.dw + g.kp_ori * e + g.kd_ori * (ref.w - fr.vel[3:])
        tasks.append(Task(lo.agent_rows(fr.agent, fr.J[3:]), dw - fr.drift[3:], g.w_ori))
        R_b = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        R_b0 = pin.Quaternion(ref.q[6], ref.q[3], ref.q[4], ref.q[5]).toRotationMatrix()
        e_b = R_b.T @ pin.log3(R_b0 @ R_b.T)   # base-frame error (free-flyer LOCAL rates)
        dwb = g.kp_posture * e_b - g.kd_posture * v[3:6]
        tasks.append(Task(lo.agent_rows(0, np.eye(lo.agent_nv[0])[3:6]), dwb, g.w_base))
        rows = np.zeros((len(self.joint_iq), lo.n))
        for j, (k, d) in enumerate(lo.tau_dofs):
            rows[j, lo.agent[k].start + d] = 1.0
        r = (g.kp_posture * (ref.q[self.joint_iq] - q[self.joint_iq])
             - g.kd_posture * v[self.joint_iv])
        tasks.append(Task(rows, r, g.w_posture))
        return tasks


__all__ = ["BalanceGains", "BalanceRobot", "Reference"]
