"""The simulated system: a Pinocchio tree model plus its loop closures, feet and actuators.

Conventions: Pinocchio world frame z-up, ground plane ``z = ground_z`` [m] with normal +z; all
constraint rows are expressed in the world-aligned frame (LOCAL_WORLD_ALIGNED, linear part).
A loop closure is a 3D point constraint between two points fixed on two joints (the declaration
of a ``pinocchio.RigidConstraintModel`` of type CONTACT_3D); for a planar loop one of its three
rows is redundant, which the solver handles (least-squares multipliers, unique accelerations).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError


@dataclass
class SimModel:
    """A tree model with frames added for every constraint point.

    Attributes: ``model``/``data`` (private copies), ``closures`` (pairs of frame ids),
    ``feet`` (leg name -> frame id of the contact point), ``act_q``/``act_v`` (indices of the
    actuated joints in q and v, in the order of the plan's ``q_active``), ``ground_z`` [m].
    """

    model: pin.Model
    data: pin.Data
    closures: list[tuple[int, int]]
    feet: dict[str, int]
    act_q: np.ndarray
    act_v: np.ndarray
    ground_z: float = 0.0
    closure_names: list[str] = field(default_factory=list)

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    @property
    def nq(self) -> int:
        return int(self.model.nq)


def _joint_id(model: pin.Model, name: str) -> int:
    if not model.existJointName(name):
        raise InputError(f"simulation: joint '{name}' not in the model")
    return int(model.getJointId(name))


def build_sim_model(
    model: pin.Model,
    loop_closures: Sequence[pin.RigidConstraintModel | tuple[str, str]],
    feet: Mapping[str, tuple[int, pin.SE3] | str],
    actuated_joints: Sequence[str],
    ground_z: float = 0.0,
) -> SimModel:
    """Copy ``model`` and add one frame per constraint point.

    ``loop_closures``: CONTACT_3D RigidConstraintModels between two joints (joint2 may be 0, the
    world) or pairs of existing frame names that must coincide. ``feet``: leg name -> (parent
    joint id, placement of the contact point) or the name of an existing frame.
    ``actuated_joints``: revolute joint names, in plan order.
    """
    m = pin.Model(model)
    closures: list[tuple[int, int]] = []
    names: list[str] = []
    for i, cm in enumerate(loop_closures):
        if isinstance(cm, tuple):
            for name in cm:
                if not m.existFrame(name):
                    raise InputError(f"simulation: closure frame '{name}' not in the model")
            closures.append((int(m.getFrameId(cm[0])), int(m.getFrameId(cm[1]))))
            names.append(f"{cm[0]}={cm[1]}")
            continue
        if cm.type != pin.ContactType.CONTACT_3D:
            raise InputError("simulation: only CONTACT_3D loop closures are supported")
        f1 = m.addFrame(
            pin.Frame(f"_sim_cl{i}_a", int(cm.joint1_id), pin.SE3(cm.joint1_placement),
                      pin.FrameType.OP_FRAME)
        )
        f2 = m.addFrame(
            pin.Frame(f"_sim_cl{i}_b", int(cm.joint2_id), pin.SE3(cm.joint2_placement),
                      pin.FrameType.OP_FRAME)
        )
        closures.append((int(f1), int(f2)))
        names.append(cm.name or f"closure{i}")
    foot_ids: dict[str, int] = {}
    for leg, spec in feet.items():
        if isinstance(spec, str):
            if not m.existFrame(spec):
                raise InputError(f"simulation: foot frame '{spec}' not in the model")
            foot_ids[leg] = int(m.getFrameId(spec))
        else:
            jid, placement = spec
            foot_ids[leg] = int(
                m.addFrame(pin.Frame(f"_sim_foot_{leg}", int(jid), pin.SE3(placement),
                                     pin.FrameType.OP_FRAME))
            )
    jids = [_joint_id(m, n) for n in actuated_joints]
    for n, j in zip(actuated_joints, jids, strict=True):
        if m.joints[j].nv != 1:
            raise InputError(f"simulation: actuated joint '{n}' must have one dof")
    act_q = np.array([m.joints[j].idx_q for j in jids], dtype=int)
    act_v = np.array([m.joints[j].idx_v for j in jids], dtype=int)
    return SimModel(m, m.createData(), closures, foot_ids, act_q, act_v, float(ground_z), names)


@dataclass
class Kinematics:
    """Everything one step needs at (q, v): mass matrix, bias, constraint rows [SI units]."""

    M: np.ndarray
    b: np.ndarray
    J_cl: np.ndarray
    drift_cl: np.ndarray
    err_cl: np.ndarray
    J_foot: dict[str, np.ndarray]
    drift_foot: dict[str, np.ndarray]
    p_foot: dict[str, np.ndarray]
    v_foot: dict[str, np.ndarray]


def evaluate_positions(sim: SimModel, q: np.ndarray):
    """Mass matrix, closure Jacobian/residual and foot Jacobians/positions at q (no velocities)."""
    m, d = sim.model, sim.data
    pin.computeJointJacobians(m, d, q)
    pin.crba(m, d, q)
    M = np.triu(d.M) + np.triu(d.M, 1).T
    rows, errs = [], []
    for f1, f2 in sim.closures:
        J1 = pin.getFrameJacobian(m, d, f1, pin.LOCAL_WORLD_ALIGNED)[:3]
        J2 = pin.getFrameJacobian(m, d, f2, pin.LOCAL_WORLD_ALIGNED)[:3]
        rows.append(J1 - J2)
        errs.append(d.oMf[f1].translation - d.oMf[f2].translation)
    J_cl = np.vstack(rows) if rows else np.zeros((0, m.nv))
    err_cl = np.concatenate(errs) if errs else np.zeros(0)
    J_foot, p_foot = {}, {}
    for leg, f in sim.feet.items():
        J_foot[leg] = pin.getFrameJacobian(m, d, f, pin.LOCAL_WORLD_ALIGNED)[:3].copy()
        p_foot[leg] = d.oMf[f].translation.copy()
    return M, J_cl, err_cl, J_foot, p_foot


def evaluate(sim: SimModel, q: np.ndarray, v: np.ndarray, pos=None) -> Kinematics:
    """Full evaluation; ``pos`` reuses a previous ``evaluate_positions(sim, q)``."""
    m, d = sim.model, sim.data
    M, J_cl, err_cl, J_foot, p_foot = pos if pos is not None else evaluate_positions(sim, q)
    pin.forwardKinematics(m, d, q, v, np.zeros(m.nv))
    drift = []
    for f1, f2 in sim.closures:
        a1 = pin.getFrameClassicalAcceleration(m, d, f1, pin.LOCAL_WORLD_ALIGNED).linear
        a2 = pin.getFrameClassicalAcceleration(m, d, f2, pin.LOCAL_WORLD_ALIGNED).linear
        drift.append(a1 - a2)
    drift_cl = np.concatenate(drift) if drift else np.zeros(0)
    drift_foot, v_foot = {}, {}
    for leg, f in sim.feet.items():
        drift_foot[leg] = pin.getFrameClassicalAcceleration(
            m, d, f, pin.LOCAL_WORLD_ALIGNED).linear.copy()
        v_foot[leg] = J_foot[leg] @ v
    b = pin.nonLinearEffects(m, d, q, v).copy()
    return Kinematics(M, b, J_cl, drift_cl, err_cl, J_foot, drift_foot, p_foot, v_foot)
