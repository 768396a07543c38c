"""The walking controller's weighted tasks of the whole-body QP, as pure functions on arrays.

Each returns a :class:`~aslb_coop.wbc.qp.Task` ``w |J x - r|^2`` over the QP's acceleration
unknowns (n columns); ``a0`` is the first column of the body agent (its base: linear
acceleration in the base frame, then the local angular acceleration). The walker composes them:
body attitude, base height, the CoM shift of the start phase (heading-frame rows), the swing
foot and the joint damping of both legs.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.control.swing import min_jerk
from aslb_coop.wbc.qp import Task


def attitude_task(n: int, a0: int, R: np.ndarray, R_ref: np.ndarray, omega_local: np.ndarray,
                  yaw_rate: float, kp: float, kd: float, w_axes: np.ndarray) -> Task:
    """Body attitude PD on the LOCAL angular acceleration: R (world <- body) to R_ref, the
    angular velocity omega_local [rad/s] to the yaw rate [rad/s] about world z; w_axes (3,)
    the weights of the body axes."""
    e = pin.log3(R.T @ R_ref)
    J = np.zeros((3, n))
    J[:, a0 + 3:a0 + 6] = np.eye(3)
    w_ref = R.T @ np.array([0.0, 0.0, yaw_rate])
    return Task(J, kp * e + kd * (w_ref - omega_local), w_axes)


def attitude_weights(base_rotation: np.ndarray, w_roll: float, w_pitch: float,
                     w_yaw: float) -> np.ndarray:
    """The (roll, pitch, yaw) weights of the heading frame on the base frame's axes (the base
    frame's nominal orientation ``base_rotation``, world <- base, at zero heading)."""
    return np.abs(base_rotation.T) @ np.array([w_roll, w_pitch, w_yaw])


def base_linear_jacobian(n: int, a0: int, R: np.ndarray) -> np.ndarray:
    """(3, n) world linear acceleration of the base from the body agent's base-frame one."""
    Jl = np.zeros((3, n))
    Jl[:, a0:a0 + 3] = R
    return Jl


def height_task(Jl: np.ndarray, z_err: float, vz: float, acc_bias_z: float, kp: float,
                kd: float, w: float) -> Task:
    """Base height PD: z_err [m] the height error, vz [m/s] the base vertical velocity,
    acc_bias_z [m/s^2] the velocity-product term of the world base acceleration."""
    return Task(Jl[2:3], np.array([kp * z_err - kd * vz - acc_bias_z]), w)


def horizontal_row_task(Jl: np.ndarray, a_xy: np.ndarray, direction: np.ndarray,
                        w: float) -> Task:
    """One row (unit world-horizontal ``direction``) of a horizontal base-acceleration task
    with target a_xy [m/s^2] (two point feet side by side leave the sagittal CoM motion
    underactuated: it is only reached through the body pitch, with a low weight)."""
    return Task((direction @ Jl[0:2])[None, :], np.array([direction @ a_xy]), w)


def com_shift_reference(el: float, T: float, start_xy: np.ndarray, target_xy: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Min-jerk shift of the CoM (x, y) [m] from start_xy to target_xy over 80 % of the
    phase of duration T [s], at el [s] into it: position, velocity, acceleration."""
    s, ds, dds = min_jerk(el / (0.8 * T))
    Tm = 0.8 * T
    p_ref = start_xy + s * (target_xy - start_xy)
    v_ref = ds / Tm * (target_xy - start_xy)
    a_ref = dds / Tm**2 * (target_xy - start_xy)
    return p_ref, v_ref, a_ref


def point_task(n: int, cols: slice, J: np.ndarray, drift: np.ndarray, p: np.ndarray,
               v: np.ndarray, p_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray,
               kp: float, kd: float, w: float) -> Task:
    """A point's acceleration (Jacobian J on the agent columns ``cols``, drift J' v) to
    a_ref + kp (p_ref - p) + kd (v_ref - v) [m/s^2]: the swing foot."""
    Js = np.zeros((3, n))
    Js[:, cols] = J
    return Task(Js, a_ref + kp * (p_ref - p) + kd * (v_ref - v) - drift, w)


def joint_damping_task(n: int, agent: slice, joint_rates: np.ndarray, kd: float,
                       w: float) -> Task:
    """Damping of a leg agent's active joints (its columns after the 6 of its base) toward
    zero rate: posture regularisation."""
    m = agent.stop - agent.start - 6
    Jj = np.zeros((m, n))
    Jj[:, agent.start + 6:agent.stop] = np.eye(m)
    return Task(Jj, -kd * joint_rates, w)


__all__ = ["attitude_task", "attitude_weights", "base_linear_jacobian", "com_shift_reference",
           "height_task", "horizontal_row_task", "joint_damping_task", "point_task"]
