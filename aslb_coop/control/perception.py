"""What the walking controller perceives of the engine's state, one control tick at a time.

Three modes (:class:`Perception`):

* ``ideal``: the engine's state itself (the privileged path, for comparison);
* legacy noise: the engine's state plus white noise and the complementary filter
  (:mod:`.estimator`, ``ClosedLoopConfig.noise``);
* ``sensors``: the robot's sensors (:mod:`.sensors`) and the base estimator
  (:mod:`.base_estimator`): the controller sees only the IMU, the encoders and (optionally)
  the foot switches; contacts come from the estimated foot force and the gait phase.

The truth (engine state) enters only :meth:`Perception.__call__`'s sensor models; the logs
keep the estimate beside the truth for the estimator's errors.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.control.base_estimator import BaseEstimator, EstimatorConfig, estimator_errors
from aslb_coop.control.contact_detect import foot_forces
from aslb_coop.control.estimator import ConfigurationFilter
from aslb_coop.control.measure import Measured
from aslb_coop.control.sensors import SensorParams, Sensors


def base_rotation_of(q: np.ndarray) -> np.ndarray:
    return pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()


class Perception:
    """``me, contact = perception(state, ctrl)``: the controller's Measured and contact flags;
    ``robot`` the controller's hook (its model may differ from the engine's); with sensors,
    ``align_s`` [s] of standing still align the estimator before the walk."""

    def __init__(self, robot, dt: float, q0: np.ndarray, seed: int = 0,
                 sensors: SensorParams | None = None, estimator: EstimatorConfig | None = None,
                 noise: tuple[float, float, float | None] = (0.0, 0.0, None),
                 filter_tau: float = 0.0, align_s: float = 0.5) -> None:
        self.robot, self.dt = robot, float(dt)
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.filt = ConfigurationFilter(filter_tau) if filter_tau > 0 else None
        self.est: BaseEstimator | None = None
        self.log: dict[str, list] = {"t": [], "p_true": [], "v_true": [], "p_est": [],
                                     "v_est": [], "contact_est": [], "force_est": []}
        self.prev: Measured | None = None
        if sensors is not None and not sensors.ideal:
            joints, _ = robot.joint_state(q0, np.zeros(len(q0) - 1))
            self.sensors = Sensors(sensors, dt, len(joints), seed)
            me0 = robot.measure(q0, np.zeros(len(q0) - 1))
            self.est = BaseEstimator(robot, sensors, estimator or EstimatorConfig(), dt,
                                     base_rotation_of(q0), q0[:3], 9.81 * me0.mass, seed)
            # static alignment: the robot held still at its start for ``align_s`` [s]
            R0 = base_rotation_of(q0)
            n = int(round(align_s / dt))
            if n > 0:
                still = [self.sensors(-(n - k) * dt, R0, np.zeros(3), joints)
                         for k in range(n)]
                self.est.align(still, sensors)

    @property
    def mode(self) -> str:
        if self.est is not None:
            return "estimated"
        return "noise" if self.noise[0] > 0 else "ideal"

    def __call__(self, st, ctrl) -> tuple[Measured, dict[str, bool]]:
        robot = self.robot
        if self.est is None:
            if self.noise[0] > 0:
                sig, sig_rate, sig_ang = self.noise
                q, v = robot.noisy(st.q, st.v, sig, sig_rate, self.rng, sig_ang, self.filt,
                                   self.dt)
                return robot.measure(q, v), st.contact
            return robot.measure(st.q, st.v), st.contact
        R = base_rotation_of(st.q)
        joints, _ = robot.joint_state(st.q, st.v)
        reading = self.sensors(st.t, R, R @ st.v[:3], joints,
                               {leg: float(f[2]) for leg, f in st.foot_force.items()})
        ps = ctrl.ps
        stance = {leg: not (ps.phase == "ss" and leg == ps.swing) for leg in self.est.contact}
        frac = (st.t - ps.t0) / ps.T if ps.phase == "ss" and ps.T > 0 else 0.0
        f_n = {}
        if self.prev is not None:
            f_n = {leg: float(f[2]) for leg, f in
                   foot_forces(self.prev.terms, robot.layout, ctrl.tau).items()}
        q, v = self.est(reading, stance, frac, f_n)
        me = robot.measure(q, v)
        self.prev = me
        lg = self.log
        lg["t"].append(st.t)
        lg["p_true"].append(st.q[:3].copy())
        lg["v_true"].append(R @ st.v[:3])
        lg["p_est"].append(self.est.position)
        lg["v_est"].append(self.est.velocity)
        lg["contact_est"].append([self.est.contact[k] for k in ("right", "left")])
        lg["force_est"].append([f_n.get(k, np.nan) for k in ("right", "left")])
        return me, dict(self.est.contact)

    def errors(self) -> dict[str, float]:
        """The estimator's errors against the truth over the walk ({} without sensors)."""
        if self.est is None:
            return {}
        a = {k: np.asarray(v, dtype=float) for k, v in self.log.items()}
        return estimator_errors(a["t"], a["p_true"], a["v_true"], a["p_est"], a["v_est"])


__all__ = ["Perception"]
