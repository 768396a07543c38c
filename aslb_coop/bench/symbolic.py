"""Symbolic size of the EoM: CasADi instruction counts of M, C v and G (adam-robotics backend).

The pip wheel of pin has no ``pinocchio.casadi``, so the expressions come from adam's CasADi
backend reading the SAME URDF text as Pinocchio. Conventions (chosen to equal Pinocchio):
body-fixed base velocity (Pinocchio's free-flyer ``v = [v_local, w_local]``), gravity
``[0, 0, -9.81]`` [m/s^2], joints in Pinocchio's order. A floating base enters as the 4x4
homogeneous transform ``H`` (symbolic); a fixed base substitutes ``H = I`` before counting, so
constant folding removes the base. Counts are ``casadi.Function.n_instructions()`` of SX
functions built with common-subexpression elimination (adam's default ``cse=True``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

GRAVITY = np.array([0.0, 0.0, -9.81, 0.0, 0.0, 0.0])  # [m/s^2], Pinocchio's default


@dataclass(frozen=True)
class EomSize:
    """Instruction counts of one model's EoM terms."""

    nv: int
    M: int
    Cv: int
    G: int

    @property
    def total(self) -> int:
        return self.M + self.Cv + self.G

    def as_dict(self) -> dict[str, int]:
        return {**asdict(self), "total": self.total}


def _patch_adam_prismatic() -> None:
    """Two adam 0.5 prismatic-joint bugs, fixed in place (idempotent):

    * the motion subspace is built as a 12-vector (three 3-vectors of zeros after the axis
      instead of three zeros): make it ``[axis; 0, 0, 0]``;
    * the joint transform translates along the axis in the PARENT frame (``p = xyz + q axis``)
      while URDF's axis is in the joint frame: ``p = xyz + R(rpy) q axis`` (they differ when the
      joint origin is rotated, e.g. panda's fingers once the hand is merged into link 7).
    """
    from adam.core.spatial_math import SpatialMath
    from adam.model.std_factories.std_joint import StdJoint

    if getattr(StdJoint, "_aslb_patched", False):
        return
    original = StdJoint.motion_subspace

    def motion_subspace(self):
        if self.type == "prismatic":
            z = self.math.zeros(1)
            a = self.axis
            return self.math.vertcat(a[0], a[1], a[2], z, z, z)
        return original(self)

    def h_prismatic_joint(self, xyz, rpy, axis, q):
        R = self.R_from_RPY(rpy)
        return self.homogeneous(R, xyz + R @ (q * axis))

    StdJoint.motion_subspace = motion_subspace
    SpatialMath.H_prismatic_joint = h_prismatic_joint
    StdJoint._aslb_patched = True


def kindyn(urdf_xml: str, joints: list[str]):
    """adam ``KinDynComputations`` on URDF text, in Pinocchio's conventions (see module doc)."""
    from adam import Representations
    from adam.casadi import KinDynComputations

    _patch_adam_prismatic()
    kd = KinDynComputations(urdf_xml, list(joints), gravity=GRAVITY)
    kd.set_frame_velocity_representation(Representations.BODY_FIXED_REPRESENTATION)
    return kd


def rigid_body_functions(inertia: np.ndarray) -> dict:
    """EoM of one free rigid body with 6x6 spatial inertia ``inertia`` (body frame, [lin, ang]).

    Newton-Euler in body coordinates: ``M = I`` (constant), ``C v = v x* (I v)`` and
    ``G = I [R^T (-g); 0]`` with ``R`` the rotation block of ``H`` (what adam cannot build for
    an agent with no joints, e.g. a root agent that is a single body).
    """
    import casadi as cs

    H = cs.SX.sym("H", 4, 4)
    vb = cs.SX.sym("v_b", 6)
    Ic = cs.DM(inertia)
    h = cs.mtimes(Ic, vb)
    lin, ang, p, l = vb[:3], vb[3:], h[:3], h[3:]
    cv = cs.vertcat(cs.cross(ang, p), cs.cross(lin, p) + cs.cross(ang, l))
    a_g = cs.vertcat(cs.mtimes(H[:3, :3].T, cs.DM(-GRAVITY[:3])), cs.DM.zeros(3))
    opts = {"cse": True}
    return {
        "M": cs.Function("M", [H], [cs.SX(Ic)], opts),
        "Cv": cs.Function("Cv", [H, vb], [cv], opts),
        "G": cs.Function("G", [H], [cs.mtimes(Ic, a_g)], opts),
    }


def eom_functions(urdf_xml: str, joints: list[str], floating: bool = True,
                  inertia: np.ndarray | None = None) -> dict:
    """CasADi Functions ``M(H, s)``, ``Cv(H, s, vb, sd)``, ``G(H, s)`` (``H`` dropped if fixed).

    A floating model without joints needs ``inertia`` (its 6x6 spatial inertia): see
    :func:`rigid_body_functions`.
    """
    import casadi as cs

    if not joints:
        if not floating or inertia is None:
            raise ValueError("a model without joints needs floating=True and its inertia")
        return rigid_body_functions(inertia)
    kd = kindyn(urdf_xml, joints)
    fM, fC, fG = kd.mass_matrix_fun(), kd.coriolis_term_fun(), kd.gravity_term_fun()
    if floating:
        return {"M": fM, "Cv": fC, "G": fG}
    n = kd.NDoF
    s, sd = cs.SX.sym("s", n), cs.SX.sym("sd", n)
    eye = cs.DM.eye(4)
    zero6 = cs.DM.zeros(6)
    return {
        "M": cs.Function("M", [s], [fM(eye, s)[6:, 6:]], {"cse": True}),
        "Cv": cs.Function("Cv", [s, sd], [fC(eye, s, zero6, sd)[6:]], {"cse": True}),
        "G": cs.Function("G", [s], [fG(eye, s)[6:]], {"cse": True}),
    }


def eom_size(urdf_xml: str, joints: list[str], floating: bool = True,
             inertia: np.ndarray | None = None) -> EomSize:
    """Instruction counts of M, C v and G for one model."""
    f = eom_functions(urdf_xml, joints, floating, inertia)
    nv = len(joints) + (6 if floating else 0)
    return EomSize(nv, int(f["M"].n_instructions()), int(f["Cv"].n_instructions()),
                   int(f["G"].n_instructions()))


def pin_state_to_adam(model, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio ``q`` (free-flyer ``[p, quat xyzw]`` first) -> adam's ``(H, s)``.

    Joints with ``nq = 2`` (continuous: ``[cos, sin]``) become their angle ``atan2(sin, cos)``.
    """
    import pinocchio as pin

    floating = model.joints[1].shortname() == "JointModelFreeFlyer"
    H = pin.XYZQUATToSE3(q[:7]).homogeneous if floating else np.eye(4)
    s = []
    for j in range(2 if floating else 1, model.njoints):
        jm = model.joints[j]
        qj = q[jm.idx_q: jm.idx_q + jm.nq]
        s.append(np.arctan2(qj[1], qj[0]) if jm.nq == 2 else qj[0])
    return H, np.asarray(s, dtype=float)


def case_size(mc) -> EomSize:
    """:func:`eom_size` of a :class:`aslb_coop.bench.cases.ModelCase`."""
    inertia = None
    if not mc.joints:
        inertia = np.asarray(mc.model.inertias[1].matrix())
    return eom_size(mc.urdf, mc.joints, mc.floating, inertia)


def movable_joint_names(model) -> list[str]:
    """Pinocchio's 1-DoF joints in its order (the root free-flyer excluded)."""
    return [model.names[j] for j in range(1, model.njoints)
            if model.joints[j].shortname() != "JointModelFreeFlyer"]
