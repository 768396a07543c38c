"""The project's own constrained simulator (:mod:`aslb_coop.simulate`) behind :class:`Engine`.

Physics unchanged: :func:`aslb_coop.simulate.integrator.step` (KKT constrained dynamics,
Coulomb point contacts with an active set, plastic impacts, post-stabilisation) on the robot's
:class:`~aslb_coop.simulate.model.SimModel` (:func:`aslb_coop.engines.engine_robot.engine_robot`:
the ASLB's :func:`aslb_coop.simulate.rollout.aslb_sim_model`, or a profiled robot's tree with
its contact points). The engine only adds the bookkeeping of the interface: the actuated
torques go to ``SimModel.act_v`` (clamped at the robot's limits when it declares them), an
external world force on the body origin enters as the generalized force ``[R^T f; 0]``
(free-flyer LOCAL velocity). A ``terrain`` (:mod:`.terrain`) shapes the simulator's ground
(:attr:`SimSettings.terrain`: each contact against the terrain's tangent plane under it).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.engines.base import EngineState
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.engines.terrain import Terrain
from aslb_coop.errors import InputError
from aslb_coop.simulate.contact import FREE
from aslb_coop.simulate.integrator import SimSettings, initial_contacts, step
from aslb_coop.simulate.model import evaluate_positions
from aslb_coop.wbc.profile import RobotProfile


class PinocchioEngine:
    """:class:`Engine` on the Pinocchio constrained simulator. mu [-], h [s], ground_z [m];
    ``robot``: a name of :func:`~aslb_coop.engines.engine_robot.engine_robot`; ``terrain``:
    the ground's shape on ground_z (None or flat: the plane)."""

    name = "pinocchio"

    def __init__(self, mu: float = 0.7, h: float = 1e-3, ground_z: float = 0.0,
                 robot: str | RobotProfile = "aslb", terrain: Terrain | None = None) -> None:
        if not (np.isfinite(mu) and mu > 0 and np.isfinite(h) and h > 0):
            raise InputError(f"pinocchio engine needs mu > 0 and h > 0, got mu={mu}, h={h}")
        self.h = float(h)
        self.robot = engine_robot(robot)
        self.sim = self.robot.sim_model(ground_z)
        self.terrain = None if terrain is None or terrain.flat else terrain
        self.settings = SimSettings(h=self.h, mu=float(mu), terrain=self.terrain)
        self.contacts: dict = {}
        self.q = pin.neutral(self.sim.model)
        self.v = np.zeros(self.sim.nv)
        self.t = 0.0
        self.forces: dict[str, np.ndarray] = {}
        self.f_ext = np.zeros(3)

    @property
    def mu(self) -> float:
        """Friction coefficient [-]."""
        return float(self.settings.mu)

    @property
    def ground_z(self) -> float:
        """Height of the ground plane [m]."""
        return float(self.sim.ground_z)

    @property
    def legs(self) -> list[str]:
        """Contact names, in the robot's order."""
        return list(self.robot.contacts) if self.robot.soles else list(self.sim.feet)

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Place the robot at (q, v), time 0, forces cleared; feet within 0.1 mm of the ground
        start sticking."""
        q = np.array(q, dtype=float).reshape(-1)
        v = np.array(v, dtype=float).reshape(-1)
        if q.shape != (self.sim.nq,) or v.shape != (self.sim.nv,) or not (
                np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
            raise InputError(f"pinocchio engine: q and v must be {self.sim.nq} and "
                             f"{self.sim.nv} finite numbers")
        q[3:7] /= np.linalg.norm(q[3:7])
        self.q, self.v = q, v
        self.contacts = initial_contacts(self.sim, q, tol=1e-4, terrain=self.terrain)
        self.t, self.forces, self.f_ext = 0.0, {}, np.zeros(3)

    def step(self, tau: np.ndarray, n: int = 1) -> None:
        """``n`` steps holding the actuated torques ``tau`` [N m] (robot's torque order)."""
        tau = np.asarray(tau, dtype=float).reshape(-1)
        nu = self.robot.nu
        if tau.shape != (nu,):
            raise InputError(f"the engine takes the {nu} actuated torques [N m] "
                             f"({', '.join(self.robot.actuated)})")
        if self.robot.torque_limit is not None:
            tau = np.clip(tau, -self.robot.torque_limit, self.robot.torque_limit)
        for _ in range(int(n)):
            gen = np.zeros(self.sim.nv)
            gen[self.sim.act_v] = tau
            if np.any(self.f_ext):
                R = pin.Quaternion(self.q[6], self.q[3], self.q[4], self.q[5]).toRotationMatrix()
                gen[:3] += R.T @ self.f_ext
            q1, v1, _, _, info = step(self.sim, self.q, self.v, gen, self.contacts,
                                      self.settings)
            self.q, self.v, self.forces = q1, v1, info.forces
            self.t += self.h

    def state(self) -> EngineState:
        """A sole (:mod:`.sole`) is in contact when a corner is; its force is their sum."""
        pts = {leg: self.robot.sim_points(leg) for leg in self.legs}
        contact = {leg: any(self.contacts[p].mode != FREE for p in pts[leg])
                   if self.contacts else False for leg in self.legs}
        force = {leg: np.sum([np.array(self.forces.get(p, np.zeros(3)), dtype=float)
                              for p in pts[leg]], axis=0) for leg in self.legs}
        return EngineState(self.t, self.q.copy(), self.v.copy(), contact, force)

    def contact_points(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(contact name, world point [m], world force [N]) of every loaded simulator point
        (a sole's corners) at the last step."""
        p_foot = evaluate_positions(self.sim, self.q)[4]
        return [(leg, p_foot[p].copy(), np.array(self.forces[p], dtype=float))
                for leg in self.legs for p in self.robot.sim_points(leg)
                if p in self.forces and np.any(self.forces[p])]

    def set_external_force(self, f_world: np.ndarray) -> None:
        f = np.asarray(f_world, dtype=float).reshape(-1)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise InputError("external force must be 3 finite numbers [N]")
        self.f_ext = f.copy()

    def closure_residual(self) -> float:
        err = evaluate_positions(self.sim, self.q)[2]
        return float(np.abs(err).max()) if err.size else 0.0

    def stance_slips(self) -> list[float]:
        """Slip [m] of every stance so far, as the simulator measures it."""
        out: list[float] = []
        for c in self.contacts.values():
            out.extend(c.slips())
        return out


__all__ = ["PinocchioEngine"]
