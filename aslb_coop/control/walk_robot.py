"""The robot hooks of the walking controller: what :func:`walk_closed_loop` needs of a robot.

A :class:`WalkRobot` measures the controller's view of an engine state (the whole-body QP's
terms plus base, CoM and feet, :class:`~aslb_coop.control.measure.Measured`), gives the QP's
layout, the standing start, the base frame's nominal orientation and the torque limit, and
adds sensor noise in its own coordinates. :class:`AslbWalkRobot` is the ASLB's (reduced
split, 5R closures); :class:`~aslb_coop.control.split_walk_robot.SplitWalkRobot` serves any
profiled URDF robot.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
import pinocchio as pin

from aslb_coop.control.estimator import ConfigurationFilter
from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.measure import Measured, WbcModel
from aslb_coop.control.model_error import ModelError, perturb_inertias
from aslb_coop.robots.aslb import kinematics as kin
from aslb_coop.robots.aslb.closed_loop import (
    active_to_tree,
    tree_model,
    tree_to_active,
    velocity_map,
)
from aslb_coop.robots.aslb.params import LEGS, nominal_base_placement, nominal_base_rotation
from aslb_coop.simulate.model import SimModel
from aslb_coop.simulate.rollout import aslb_sim_model
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.profile import PROFILES


class WalkRobot(Protocol):
    """What the closed-loop walk needs of a robot (see the module docstring)."""

    name: str
    layout: WbcLayout
    sim: SimModel | None
    base_rotation: np.ndarray
    torque_limit: np.ndarray

    def measure(self, q: np.ndarray, v: np.ndarray) -> Measured: ...

    def standing_state(self, engine, gait: GaitConfig) -> tuple[np.ndarray, np.ndarray]: ...

    def noisy(self, q: np.ndarray, v: np.ndarray, sig: float, sig_rate: float,
              rng: np.random.Generator, sig_ang: float | None = None,
              filt: ConfigurationFilter | None = None, dt: float = 0.0
              ) -> tuple[np.ndarray, np.ndarray]: ...

    def joint_state(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The encoders' joints [rad] and their rates [rad/s] (the actuated ones)."""
        ...

    def compose_state(self, p: np.ndarray, R: np.ndarray, v_local: np.ndarray,
                      omega: np.ndarray, joints: np.ndarray,
                      rates: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The engine coordinates (q, v) of a base pose and twist (F_B) and joint state."""
        ...

    def foot_kinematics(self, joints: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per foot: its position in F_B [m] and d position / d joints (3, n_joints)."""
        ...

    def with_model_error(self, err: ModelError) -> WalkRobot:
        """The same robot with its model's masses and CoMs perturbed (:mod:`.model_error`)."""
        ...


def noisy_lumped(q: np.ndarray, v: np.ndarray, sig: float, sig_rate: float,
                 rng: np.random.Generator, sig_ang: float | None = None) -> tuple[np.ndarray,
                                                                                   np.ndarray]:
    """Noise on a free-flyer + one-dof-joints state: base position [m], orientation and joint
    angles [rad] (std ``sig_ang``, default ``sig``), every rate (``sig_rate``)."""
    q = np.array(q, dtype=float)
    q[:3] += rng.normal(0.0, sig, 3)
    sa = sig if sig_ang is None else sig_ang
    R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix() @ pin.exp3(
        rng.normal(0.0, sa, 3))
    q[3:7] = pin.Quaternion(R).coeffs()
    q[7:] += rng.normal(0.0, sa, q.size - 7)
    return q, np.asarray(v, dtype=float) + rng.normal(0.0, sig_rate, len(v))


class AslbWalkRobot:
    """The ASLB: three reduced agents (:class:`~aslb_coop.control.measure.WbcModel`), the
    engine state in tree coordinates (passive joints included)."""

    name = "aslb"

    def __init__(self, ground_z: float = 0.0, model_error: ModelError | None = None) -> None:
        self.ground_z = float(ground_z)
        self.wm = WbcModel(aslb_sim_model(ground_z))
        if model_error is not None:  # the tree (CoM, momentum) and the three agents' models
            wm = self.wm
            wm.model = perturb_inertias(wm.model, model_error)
            wm.data = wm.model.createData()
            for ag in wm.agents.agents:
                ag.model = perturb_inertias(ag.model, model_error)
                ag.data = ag.model.createData()
        self.layout = self.wm.layout
        self.sim: SimModel | None = self.wm.sim
        self.base_rotation = nominal_base_rotation()
        lim = PROFILES["aslb"].torque_limit
        self.torque_limit = np.full(6, float(lim if isinstance(lim, float) else 12.0))

    def measure(self, q: np.ndarray, v: np.ndarray) -> Measured:
        return self.wm.measure(q, v)

    def standing_state(self, engine, gait: GaitConfig) -> tuple[np.ndarray, np.ndarray]:
        """Tree (q, v) standing still with both feet on the engine's ground, the CoM above the
        line of the feet (two point feet: the pitch about that line is free)."""
        ground_z = float(getattr(engine, "ground_z", 0.0))
        model = tree_model()
        base = pin.SE3ToXYZQUAT(nominal_base_placement(gait.height))
        base[2] += ground_z
        x_foot = 0.0
        for _ in range(8):
            feet = {leg: np.array([x_foot, -gait.height, s * 0.5 * gait.width])
                    for leg, s in (("right", 1.0), ("left", -1.0))}
            th = {leg: kin.inverse_kinematics(feet[leg], leg) for leg in LEGS}
            q = kin.tree_configuration(base, th["right"], th["left"], model)
            com = pin.centerOfMass(model, model.createData(), q)
            x_foot = float(com[0] - base[0])
        return q, np.zeros(model.nv)

    def noisy(self, q, v, sig, sig_rate, rng, sig_ang=None, filt=None, dt=0.0):
        """Noise on the active coordinates, passive ones rebuilt (closures consistent); the
        optional filter runs on the noisy active state."""
        model = self.wm.model
        q_a = tree_to_active(q, model)
        v_a = np.r_[v[:6], v[self.wm.sim.act_v]]
        q_a, v_a = noisy_lumped(q_a, v_a, sig, sig_rate, rng, sig_ang)
        if filt is not None:
            q_a = filt(q_a, v_a, dt)
        return active_to_tree(q_a, model), velocity_map(q_a, model) @ v_a

    def with_model_error(self, err: ModelError) -> AslbWalkRobot:
        return AslbWalkRobot(self.ground_z, err)

    def joint_state(self, q, v):
        """The six active joints (right theta0, 1, 3, then left) and their rates."""
        return tree_to_active(q, self.wm.model)[7:], np.asarray(v, float)[self.wm.sim.act_v]

    def compose_state(self, p, R, v_local, omega, joints, rates):
        q_a = np.r_[p, pin.Quaternion(R).coeffs(), joints]
        v_a = np.r_[v_local, omega, rates]
        model = self.wm.model
        return active_to_tree(q_a, model), velocity_map(q_a, model) @ v_a

    def foot_kinematics(self, joints):
        """The 5R legs' closed-form foot position and Jacobian (F_B)."""
        out = {}
        for k, leg in enumerate(LEGS):
            th = np.asarray(joints, float)[3 * k:3 * k + 3]
            J = np.zeros((3, 6))
            J[:, 3 * k:3 * k + 3] = kin.foot_jacobian(th, leg)
            out[leg] = (kin.foot_position(th, leg), J)
        return out


__all__ = ["AslbWalkRobot", "WalkRobot", "noisy_lumped"]
