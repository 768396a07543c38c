"""State conversion between MuJoCo and the Pinocchio tree coordinates of the same robot.

Pinocchio (free-flyer root): ``q = [p (3), quat xyzw (4), joints]``, ``v = [R' p_dot, omega_local,
joint rates]``. MuJoCo (free joint of the root body, same origin): ``qpos = [p, quat wxyz,
joints]``, ``qvel = [p_dot (world), omega_local, joint rates]``, joints in MuJoCo's own order,
matched by name. Hence ``qvel = T(q) v`` with ``T = blockdiag(R, I3, P)`` (P: permutation), and
``M_pin = T' M_mj T``, ``b_pin = T' (b_mj + M_mj Tdot v)`` with ``Tdot v = [R (omega x v_lin), 0]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aslb_coop.exceptions import InputError


@dataclass(frozen=True)
class MjCoordinates:
    """Index maps: Pinocchio ``q[pin_q] <-> qpos[mj_q]``, ``v[pin_v] <-> qvel[mj_v]`` (joints);
    the root at ``root_q``/``root_v`` in MuJoCo (Pinocchio: 0)."""

    nq: int
    nv: int
    pin_q: np.ndarray
    mj_q: np.ndarray
    pin_v: np.ndarray
    mj_v: np.ndarray
    root_q: int
    root_v: int

    @classmethod
    def match(cls, pmodel: pin.Model, mjmodel) -> MjCoordinates:
        """Maps by joint name; the Pinocchio root must be a free flyer, MuJoCo's a free joint."""
        import mujoco

        if pmodel.joints[1].shortname() != "JointModelFreeFlyer":
            raise InputError("coordinates: the Pinocchio root joint must be a free flyer")
        if mjmodel.nq != pmodel.nq or mjmodel.nv != pmodel.nv:
            raise InputError(f"coordinates: MuJoCo nq/nv {mjmodel.nq}/{mjmodel.nv} differ from "
                             f"Pinocchio {pmodel.nq}/{pmodel.nv}")
        root = mujoco.mj_name2id(mjmodel, mujoco.mjtObj.mjOBJ_JOINT, pmodel.names[1])
        if root < 0 or mjmodel.jnt_type[root] != mujoco.mjtJoint.mjJNT_FREE:
            raise InputError(f"coordinates: no free joint '{pmodel.names[1]}' in the MJCF")
        pq, mq, pv, mv = [], [], [], []
        for j in range(2, pmodel.njoints):
            jm = pmodel.joints[j]
            k = mujoco.mj_name2id(mjmodel, mujoco.mjtObj.mjOBJ_JOINT, pmodel.names[j])
            if k < 0 or jm.nq != 1 or jm.nv != 1:
                raise InputError(f"coordinates: joint '{pmodel.names[j]}' has no 1-dof match")
            pq.append(jm.idx_q)
            mq.append(int(mjmodel.jnt_qposadr[k]))
            pv.append(jm.idx_v)
            mv.append(int(mjmodel.jnt_dofadr[k]))
        return cls(int(pmodel.nq), int(pmodel.nv), np.array(pq), np.array(mq), np.array(pv),
                   np.array(mv), int(mjmodel.jnt_qposadr[root]), int(mjmodel.jnt_dofadr[root]))

    def velocity_map(self, q: np.ndarray) -> np.ndarray:
        """T (nv x nv) with ``qvel = T v``."""
        t = np.zeros((self.nv, self.nv))
        r = self.root_v
        t[r:r + 3, 0:3] = base_rotation(q)
        t[r + 3:r + 6, 3:6] = np.eye(3)
        t[self.mj_v, self.pin_v] = 1.0
        return t

    def to_mj(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(qpos, qvel) from Pinocchio (q, v)."""
        qpos, qvel = np.zeros(self.nq), np.zeros(self.nv)
        a, b = self.root_q, self.root_v
        qpos[a:a + 3] = q[:3]
        qpos[a + 3:a + 7] = [q[6], q[3], q[4], q[5]]
        qpos[self.mj_q] = q[self.pin_q]
        qvel[b:b + 3] = base_rotation(q) @ v[:3]
        qvel[b + 3:b + 6] = v[3:6]
        qvel[self.mj_v] = v[self.pin_v]
        return qpos, qvel

    def to_pin(self, qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pinocchio (q, v) from (qpos, qvel); the quaternion normalised."""
        q, v = np.zeros(self.nq), np.zeros(self.nv)
        a, b = self.root_q, self.root_v
        quat = np.asarray(qpos[a + 3:a + 7], dtype=float)
        quat = quat / np.linalg.norm(quat)
        q[:3] = qpos[a:a + 3]
        q[3:7] = [quat[1], quat[2], quat[3], quat[0]]
        q[self.pin_q] = qpos[self.mj_q]
        v[:3] = base_rotation(q).T @ qvel[b:b + 3]
        v[3:6] = qvel[b + 3:b + 6]
        v[self.pin_v] = qvel[self.mj_v]
        return q, v


def base_rotation(q: np.ndarray) -> np.ndarray:
    """World <- base rotation of a Pinocchio free-flyer configuration (quat xyzw at q[3:7])."""
    x, y, z, w = (float(c) for c in q[3:7])
    return pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
