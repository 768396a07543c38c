"""The walking controller's hook for any profiled point-foot biped (Bolt first), and for a
four-footed robot's trot (solo12): its diagonal pairs are the walker's virtual feet
(:mod:`.stance_sets`).

The robot's URDF (free-flyer root) is split at its default cuts (body | each leg, Sec. 4.3);
the whole-body QP's terms come from :class:`~aslb_coop.wbc.split_terms.SplitRobot`. The feet
are the engines' contact points (:func:`~aslb_coop.engines.engine_robot.engine_robot`: a point
fixed on each foot, the bottom of its sphere when standing), added to the model as frames, so
that controller and simulator agree on where the foot touches. The gait's numbers come from
the robot's geometry (:func:`biped_gait`, :func:`trot_gait`): nominal height, feet width
and leg length.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from aslb_coop.control.estimator import ConfigurationFilter
from aslb_coop.control.gait import GaitConfig
from aslb_coop.control.measure import Measured
from aslb_coop.control.model_error import ModelError, perturb_inertias
from aslb_coop.control.stance_sets import BIPED, StanceSets, trot_sets
from aslb_coop.control.virtual_feet import VirtualFeetMeasured
from aslb_coop.control.walk_robot import noisy_lumped
from aslb_coop.core.split import split_model
from aslb_coop.engines.engine_robot import EngineRobot, add_contact_frames, engine_robot
from aslb_coop.engines.standing import standing_state
from aslb_coop.errors import InputError
from aslb_coop.wbc.profile import RobotProfile, get_profile
from aslb_coop.wbc.split_terms import SplitRobot
from aslb_coop.wbc.terms import ContactSpec

BIPED_LEGS = ("right", "left")
#: the gaits of ``aslb-coop walk --gait``: a biped walks, a four-footed robot trots
GAITS = ("walk", "trot")


class SplitWalkRobot:
    """A profiled biped (contacts 'right' and 'left') for :func:`walk_closed_loop`: a robot
    name, or a :class:`~aslb_coop.wbc.profile.RobotProfile` (e.g. with CLI overrides);
    ``gait='trot'``: a robot with four point feet, its diagonal pairs the virtual feet."""

    def __init__(self, robot: str | RobotProfile, ground_z: float = 0.0,
                 model_error: ModelError | None = None, gait: str = "walk") -> None:
        prof = get_profile(robot) if isinstance(robot, str) else robot
        er: EngineRobot = engine_robot(prof)
        if gait not in GAITS:
            raise InputError(f"unknown gait '{gait}' (gaits: {', '.join(GAITS)})")
        if gait == "walk" and tuple(sorted(er.contacts)) != tuple(sorted(BIPED_LEGS)):
            raise InputError(f"robot '{prof.name}' is not a biped: its contacts are "
                             f"{', '.join(er.contacts)} (walking needs 'right' and 'left')")
        if gait == "trot" and len(er.contacts) != 4:
            raise InputError(f"--gait trot needs a robot with four feet; robot '{prof.name}' "
                             f"has {', '.join(er.contacts)}")
        if er.soles:
            soles = ", ".join(so.name for so in er.soles)
            raise InputError(f"robot '{prof.name}': walking supports point feet only; its soles "
                             f"({soles}) balance with 'aslb-coop balance'")
        self.name = prof.name
        self.gait = gait
        self.profile = prof
        self.engine_robot = er
        self.ground_z = float(ground_z)
        model = pin.Model(er.model) if model_error is None else perturb_inertias(er.model,
                                                                                 model_error)
        frames = add_contact_frames(model, er.feet)
        self.model = model
        self.data = model.createData()
        split = split_model(model, list(prof.cuts) if prof.cuts else None)
        feet = BIPED_LEGS if gait == "walk" else tuple(er.contacts)
        self.robot = SplitRobot(split, [ContactSpec(c, model.frames[frames[c]].name)
                                        for c in feet], list(er.actuated))
        self.foot_frame = {c: frames[c] for c in feet}
        self.layout = self.robot.layout
        self.sim = er.sim_model(ground_z)
        # the nominal base orientation: the standing one (pitched so that the CoM is over the
        # feet), heading removed
        q0 = np.asarray(er.q_standing, dtype=float)
        R0 = pin.Quaternion(q0[6], q0[3], q0[4], q0[5]).toRotationMatrix()
        yaw = float(np.arctan2(R0[1, 0], R0[0, 0]))
        c, s_ = np.cos(yaw), np.sin(yaw)
        self.base_rotation = np.array([[c, s_, 0.0], [-s_, c, 0.0], [0.0, 0.0, 1.0]]) @ R0
        self.torque_limit = np.asarray(er.torque_limit, dtype=float)
        # lumped velocity indices of each leg agent's joints (its dofs after the free flyer)
        self.leg_iv: dict[str, np.ndarray] = {}
        for leg, k in zip(feet, self.layout.contact_agent, strict=True):
            a = split.agents[k]
            order = np.argsort(np.asarray(a.agent_iv))
            iv, dv = np.asarray(a.lumped_iv)[order], np.asarray(a.agent_iv)[order]
            self.leg_iv[leg] = iv[dv >= 6]
        self.stance_sets: StanceSets = BIPED
        if gait == "trot":
            q, _ = standing_state(self.profile, 0.0)
            self.stance_sets = trot_sets(self.feet_in_base(q))

    def measure(self, q: np.ndarray, v: np.ndarray) -> Measured:
        q = np.asarray(q, dtype=float)
        v = np.asarray(v, dtype=float)
        terms = self.robot.measure(q, v)
        R = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        d = self.data
        pin.computeCentroidalMomentum(self.model, d, q, v)
        rates = {leg: v[iv].copy() for leg, iv in self.leg_iv.items()}
        args = (terms, q[:3].copy(), R, R @ v[:3], v[:3].copy(), v[3:6].copy(),
                d.com[0].copy(), d.vcom[0].copy(), q, v, q.copy(), rates,
                d.hg.angular.copy(), float(d.mass[0]))
        if self.gait == "walk":
            return Measured(*args)
        return VirtualFeetMeasured(*args, sets=self.stance_sets)

    def standing_state(self, engine, gait: GaitConfig) -> tuple[np.ndarray, np.ndarray]:
        """The engines' standing state (SRDF posture, CoM over the feet) on its ground."""
        return standing_state(self.profile, engine)

    def noisy(self, q, v, sig, sig_rate, rng, sig_ang=None,
              filt: ConfigurationFilter | None = None, dt=0.0):
        qn, vn = noisy_lumped(q, v, sig, sig_rate, rng, sig_ang)
        if filt is not None:
            qn = filt(qn, vn, dt)
        return qn, vn

    def with_model_error(self, err: ModelError) -> SplitWalkRobot:
        """This robot with its controller model's masses and CoMs perturbed."""
        return SplitWalkRobot(self.profile, self.ground_z, err, self.gait)

    def joint_state(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Every joint after the free flyer (all actuated) and its rate."""
        return np.asarray(q, float)[7:].copy(), np.asarray(v, float)[6:].copy()

    def compose_state(self, p, R, v_local, omega, joints, rates):
        return (np.r_[p, pin.Quaternion(R).coeffs(), joints], np.r_[v_local, omega, rates])

    def foot_kinematics(self, joints: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Contact points in F_B [m] and their joint Jacobians, base at the origin."""
        m, d = self.model, self.data
        q = np.r_[np.zeros(6), 1.0, joints]
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return {leg: (d.oMf[f].translation.copy(), pin.getFrameJacobian(m, d, f, lwa)[:3, 6:])
                for leg, f in self.foot_frame.items()}

    def mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(self.model.inertias[j].mass for j in range(self.model.njoints)))

    def feet_in_base(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """The contact points [m] in the base frame at configuration q."""
        pin.framesForwardKinematics(self.model, self.data, q)
        T = self.data.oMi[1]
        return {c: T.actInv(self.data.oMf[f].translation) for c, f in self.foot_frame.items()}

    def geometry(self) -> dict[str, float]:
        """Standing base height [m] over the feet, feet width [m], leg length [m] (hip joint
        to contact point)."""
        q, _ = standing_state(self.profile, 0.0)
        d = self.data
        pin.framesForwardKinematics(self.model, d, q)
        feet = {leg: d.oMf[f].translation.copy() for leg, f in self.foot_frame.items()}
        c0 = next(iter(feet))  # a biped's 'right'
        ys = [p[1] for p in feet.values()]
        a = self.robot.split.agents[self.layout.contact_agent[0]]
        hip = d.oMi[self.model.getJointId(a.joints[0])].translation
        return {"height": float(q[2] - feet[c0][2]),
                "width": float(max(ys) - min(ys)),
                "leg": float(np.linalg.norm(hip - feet[c0]))}


def biped_gait(robot: SplitWalkRobot, **overrides) -> GaitConfig:
    """The gait of a point-foot biped, scaled from its geometry: the ASLB's gait (height
    0.30 m) with lengths scaled by the leg length and times by sqrt(height / 0.30), and what
    heavier legs and sphere feet need:

    * the foothold from the angular momentum about the stance contact (``momentum_state``):
      the legs' own momentum is a large part of a Bolt-like robot's, and the CoM velocity
      alone overestimates the speed a step gives (1.55 x at 0.2 m/s);
    * per-step integral gains of 0.15 on the sagittal and lateral speed (0.6 oscillates
      with the legs' momentum in the loop);
    * the start leaves the CoM 45 % of the way back from the first stance foot
      (``start_ratio``): the first single support then builds the lateral sway;
    * no early lift-off on a sliding trailing foot (``slip_lift`` 0): a rolling sphere foot
      moves its fixed contact point without slipping, which cut the double supports short;
    * a lateral step widened when the next one would be clamped (``lateral_lookahead``), and
      a swing landed early when its lateral step is cut by more than 2 cm by the no-crossing
      bound (``timing_clamp``, step timing adaptation): a push towards the stance side then
      meets the other leg's step sooner.
    """
    g = robot.geometry()
    h, leg = g["height"], g["leg"]
    ts = float(np.sqrt(h / 0.30))
    base = GaitConfig()
    width = max(g["width"], 0.1 * leg)
    cfg = replace(base, height=h, width=width, min_width=0.6 * width,
                  height_range=(0.6 * h, 1.1 * h), T_S=base.T_S * ts, T_D=base.T_D * ts,
                  T_start=base.T_start * ts, swing_height=0.1 * leg, max_reach=0.35 * leg,
                  landing_xy_max=0.25 * leg, momentum_state=True, speed_gain=0.15,
                  lateral_speed_gain=0.15, start_ratio=0.45, slip_lift=0.0,
                  lateral_lookahead=True, timing_clamp=0.02)
    return replace(cfg, **overrides) if overrides else cfg


def trot_gait(robot: SplitWalkRobot, **overrides) -> GaitConfig:
    """The trot of a four-footed robot (``gait='trot'``), scaled from its geometry like
    :func:`biped_gait`: the diagonal pairs alternate (:mod:`.stance_sets`), and

    * the two virtual feet coincide: a lateral orbit of zero width, no no-crossing bound
      (``no_crossing``), no lookahead or timing clamp;
    * a stance pair holds the yaw in single support too (``w_yaw_ss`` = ``w_yaw_ds``): two
      feet apart make a yaw couple;
    * a horizontal base task toward the commanded velocity and path (``w_velocity``): a
      diagonal pair pushes the trunk along its line, which the H-LIP (a point foot's model)
      leaves to the QP's regularisation; without it solo12 wanders +-0.3 m at a zero
      command and drifts 4 cm/s. Its path term (``kp_path`` 8 / s^2) is the integral
      action, so no per-step speed integral: with one (0.15) the two integrators wind up
      against each other on a curve, and the body, on time with the commanded heading, runs
      ahead of the path, which reads as a lateral velocity (17 mm/s at 0.2 m/s and
      0.5 rad/s); at kp_path 2 the CoM drifts 3 cm out of the commanded circle, 8 % too fast;
    * no impact-aware landing and no paper step reference (both the biped's models).
    """
    g = robot.geometry()
    h, leg = g["height"], g["leg"]
    ts = float(np.sqrt(h / 0.30))
    base = GaitConfig()
    gains = replace(base.gains, w_yaw_ss=base.gains.w_yaw_ds, w_velocity=10.0, kp_path=8.0)
    cfg = replace(base, height=h, width=0.0, min_width=0.6 * g["width"], no_crossing=False,
                  height_range=(0.6 * h, 1.1 * h), T_S=base.T_S * ts, T_D=base.T_D * ts,
                  T_start=base.T_start * ts, swing_height=0.15 * leg, max_reach=0.35 * leg,
                  landing_xy_max=0.25 * leg, speed_gain=0.0, lateral_speed_gain=0.0,
                  start_ratio=0.0, slip_lift=0.0, impact_aware=False, paper_reference=False,
                  stance=robot.stance_sets, gains=gains)
    return replace(cfg, **overrides) if overrides else cfg


__all__ = ["BIPED_LEGS", "GAITS", "SplitWalkRobot", "biped_gait", "trot_gait"]
