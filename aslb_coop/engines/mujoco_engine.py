"""A robot in MuJoCo behind the :class:`~aslb_coop.engines.base.Engine` interface.

Model: the robot's MJCF (:func:`aslb_coop.engines.engine_robot.engine_robot`): for the ASLB
:func:`~aslb_coop.engines.aslb_mjcf.aslb_mjcf` (same masses and inertias as the Pinocchio tree,
5R loops as ``connect`` equalities, spherical point feet of 2 mm radius); for a profiled robot
:func:`~aslb_coop.engines.engine_robot.robot_mjcf` (its URDF through :mod:`.mjcf`, a sphere
per foot sized from its collision geometry, motors clamped at the profile's torque limits).

Physics options (see :class:`~aslb_coop.engines.mjcf.MjcfSettings`), chosen for stiff point
contacts with little slip; measured at h = 1 ms on a robot standing under joint PD:

* ``implicitfast`` integrator (semi-implicit Euler; implicit in joint damping if any);
* Newton solver, tolerance 1e-10, up to 100 iterations: the constraint forces converge;
* pyramidal friction cone (condim 3), ``impratio`` 1;
* foot contacts (feet and ground alike, MuJoCo averages them): ``solref`` (5 ms, damping
  ratio 1) and ``solimp`` (0.99, 0.999, 1 mm): penetration under the full weight ~9e-6 m
  (3e-5 m with MuJoCo's default impedance). Stiffer (2 ms = 2 h, 1.4e-6 m) is stable at rest
  but a sliding contact then chatters (a box sliding at mu hops by up to 10 mm, 1 mm at 5 ms);
* loop closures: ``solref`` (2 h, 1), ``solimp`` (0.999, 0.9999, 1 mm): residual ~1e-6 m under
  the standing load (~1e-5 m with solimp 0.99);
* ``noslip_iterations`` 10: a post-solve projection that removes the creep of soft friction
  (a standing foot drifts 0.03 mm in 0.3 s without it, < 1 um with it), at ~0.5 us per step.

Time step: h = 1 ms (default) integrates these contacts stably (drops from 20 cm settle, the
resting normal force fluctuates by < 0.1 % of the weight); at 2 ms the same time constants
chatter. The loop residual of semi-implicit Euler grows as (h omega)^2 with the joint rates
omega: ~3e-6 m at 5 rad/s, 7e-4 m at 40 rad/s (h = 1 ms); ``integrator="RK4"`` in the
settings keeps it at 2e-6 m at 40 rad/s for ~4x the cost (7 -> 25 us per step).

State: :mod:`.mj_coordinates` converts to the Pinocchio tree coordinates. The contact forces
and flags of :meth:`MujocoEngine.state` are those of the last physics step (MuJoCo computes
them at the start of a step); after ``reset`` they are those at the reset state with zero
torque.
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np

from aslb_coop.engines.base import EngineState
from aslb_coop.engines.engine_robot import engine_robot
from aslb_coop.engines.mj_coordinates import MjCoordinates
from aslb_coop.engines.mjcf import MjcfSettings, write_mjcf
from aslb_coop.engines.terrain import Terrain
from aslb_coop.errors import InputError, SolverError
from aslb_coop.wbc.profile import RobotProfile

#: MuJoCo options of the engine (h, mu, ground and the 2 h closure time constant set by the
#: constructor).
DEFAULT_SETTINGS = MjcfSettings()


def _vector(x, n: int, what: str) -> np.ndarray:
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise InputError(f"{what} must be {n} finite numbers")
    return a


class MujocoEngine:
    """MuJoCo simulator of a robot: friction ``mu`` [-], step ``h`` [s], ground ``ground_z`` [m].

    ``closure_tol`` [m]: largest loop-closure error accepted by :meth:`reset`; ``robot``: a
    name of :func:`~aslb_coop.engines.engine_robot.engine_robot`; ``foot_radius`` [m]: the
    ASLB's foot spheres (None: 2 mm; other robots take theirs from the URDF); ``terrain``
    (:mod:`.terrain`; None: flat): the ground is then a height field at ``ground_z`` plus
    the terrain's height.
    """

    name = "mujoco"
    #: Depth [m] at which :func:`aslb_coop.engines.standing.standing_state` starts the contact
    #: points: MuJoCo makes a contact only at a negative distance, and its soft contacts rest
    #: ~8 um deep under Bolt's weight (9 um the ASLB's); feet placed exactly on the plane
    #: would fall through it for two steps first.
    rest_depth = 1e-5

    def __init__(self, mu: float = 0.7, h: float = 1e-3, ground_z: float = 0.0,
                 settings: MjcfSettings | None = None, foot_radius: float | None = None,
                 closure_tol: float = 1e-6, robot: str | RobotProfile = "aslb",
                 terrain: Terrain | None = None) -> None:
        if not (0.0 < h <= 1e-2) or not (mu >= 0.0):
            raise InputError(f"mujoco engine: need 0 < h <= 0.01 s and mu >= 0 (got h={h}, "
                             f"mu={mu})")
        self.h, self.mu, self.ground_z = float(h), float(mu), float(ground_z)
        self.closure_tol = float(closure_tol)
        self.settings = settings or replace(DEFAULT_SETTINGS, closure_solref=(2.0 * h, 1.0))
        self.terrain = None if terrain is None or terrain.flat else terrain
        if self.terrain is not None:
            self.settings = replace(self.settings, terrain=self.terrain)
        self.robot = engine_robot(robot)
        self.mjcf = self.robot.mjcf(replace(self.settings, mu=self.mu, h=self.h), self.ground_z,
                                    foot_radius)
        self.model = mujoco.MjModel.from_xml_string(self.mjcf)
        self.data = mujoco.MjData(self.model)
        self._kin = mujoco.MjData(self.model)
        self.coords = MjCoordinates.match(self.robot.model, self.model)
        m = self.model
        self._foot_geom = {leg: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, leg)
                           for leg in self.robot.contacts}
        self._base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.robot.base)
        self._lever_local = -np.array(m.body_ipos[self._base])  # CoM -> origin [m, body]
        sid = [int(m.eq_obj1id[k]) for k in range(m.neq)] + [int(m.eq_obj2id[k])
                                                             for k in range(m.neq)]
        self._sites_a, self._sites_b = np.array(sid[:m.neq]), np.array(sid[m.neq:])
        self._f_ext = np.zeros(3)
        self._f6 = np.zeros(6)

    # -- Engine interface -------------------------------------------------------------------
    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Place the robot at (q, v): InputError if a loop is open by more than
        ``closure_tol``; v is projected (mass metric) onto the closures' tangent space."""
        c = self.coords
        q = _vector(q, c.nq, "q")
        v = _vector(v, c.nv, "v")
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[:], d.qvel[:] = c.to_mj(q, v)
        res = self.closure_residual()
        if res > self.closure_tol:
            raise InputError(f"mujoco engine: loop closure open by {res:.3g} m at reset "
                             f"(tolerance {self.closure_tol:g} m)")
        d.qvel[:] = self._project_velocity(np.array(d.qvel))
        self._f_ext[:] = 0.0
        mujoco.mj_forward(m, d)

    def step(self, tau: np.ndarray, n: int = 1) -> None:
        """``n`` physics steps with the actuated torques ``tau`` [N m] in the robot's order
        (clamped at the motors' ctrlrange: +-12 N m for the ASLB, the profile's limits
        otherwise); SolverError if MuJoCo diverges."""
        m, d = self.model, self.data
        d.ctrl[:] = _vector(tau, m.nu, "tau")
        if int(n) < 1:
            raise InputError(f"mujoco engine: the number of steps must be >= 1, got {n}")
        bad = d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number
        if not np.any(self._f_ext):
            d.xfrc_applied[self._base] = 0.0
            mujoco.mj_step(m, d, nstep=int(n))
        else:
            rot = np.zeros(9)
            a = self.coords.root_q + 3
            for _ in range(int(n)):    # the CoM -> origin lever at the step's start attitude
                mujoco.mju_quat2Mat(rot, d.qpos[a:a + 4])
                d.xfrc_applied[self._base, :3] = self._f_ext
                d.xfrc_applied[self._base, 3:] = np.cross(rot.reshape(3, 3) @ self._lever_local,
                                                          self._f_ext)
                mujoco.mj_step(m, d)
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number != bad:
            raise SolverError("mujoco step", "unstable",
                              "non-finite or huge accelerations (MuJoCo reset the state)")

    def state(self) -> EngineState:
        """Time [s], (q, v) in Pinocchio coordinates, contact flags and world foot forces [N]."""
        d = self.data
        q, v = self.coords.to_pin(d.qpos, d.qvel)
        forces = {leg: np.zeros(3) for leg in self.robot.contacts}
        for leg, _, f in self.contact_points():
            forces[leg] += f
        contact = {leg: bool(forces[leg][2] > 0.0) for leg in self.robot.contacts}
        return EngineState(float(d.time), q, v, contact, forces)

    def contact_points(self) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """(contact name, world point [m], world force on the robot [N]) of every MuJoCo
        contact of a foot or sole geom at the last step (a box sole: up to its 4 corners)."""
        d, out = self.data, []
        for i in range(d.ncon):
            con = d.contact[i]
            for leg, g in self._foot_geom.items():
                if g in (con.geom1, con.geom2):
                    mujoco.mj_contactForce(self.model, d, i, self._f6)
                    fw = con.frame.reshape(3, 3).T @ self._f6[:3]
                    out.append((leg, np.array(con.pos), fw if g == con.geom2 else -fw))
        return out

    def set_external_force(self, f_world: np.ndarray) -> None:
        """Force [N] (world) at the base_link origin, held until changed (zeros: none)."""
        self._f_ext[:] = _vector(f_world, 3, "external force")

    def closure_residual(self) -> float:
        """Largest distance between the two anchors of a connect constraint [m]."""
        k = self._kin
        k.qpos[:] = self.data.qpos
        mujoco.mj_kinematics(self.model, k)
        if self._sites_a.size == 0:
            return 0.0
        gap = k.site_xpos[self._sites_a] - k.site_xpos[self._sites_b]
        return float(np.linalg.norm(gap, axis=1).max())

    # -- extras -----------------------------------------------------------------------------
    def write_mjcf(self, path) -> None:
        """Write the MJCF of this engine to ``path``."""
        write_mjcf(path, self.mjcf)

    def mass_matrix(self) -> np.ndarray:
        """MuJoCo's joint-space inertia at the current qpos (MuJoCo coordinates) [SI]."""
        k = self._kin
        k.qpos[:] = self.data.qpos
        mujoco.mj_forward(self.model, k)
        return full_mass_matrix(self.model, k)

    def _project_velocity(self, qvel: np.ndarray) -> np.ndarray:
        """Mass-orthogonal projection of qvel onto ker J (J: connect-anchor Jacobian)."""
        if self._sites_a.size == 0:
            return qvel
        m, k = self.model, self._kin
        k.qpos[:] = self.data.qpos
        mujoco.mj_forward(m, k)
        jac = np.zeros((3 * m.neq, m.nv))
        ja, jb = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        for i, (a, b) in enumerate(zip(self._sites_a, self._sites_b, strict=True)):
            mujoco.mj_jacSite(m, k, ja, None, int(a))
            mujoco.mj_jacSite(m, k, jb, None, int(b))
            jac[3 * i:3 * i + 3] = ja - jb
        minv_jt = np.linalg.solve(full_mass_matrix(m, k), jac.T)
        lam = np.linalg.lstsq(jac @ minv_jt, jac @ qvel, rcond=1e-10)[0]
        return qvel - minv_jt @ lam



def full_mass_matrix(model, data) -> np.ndarray:
    """Dense joint-space inertia of ``data`` (after mj_forward) [SI]; MuJoCo 3 and 4 APIs."""
    out = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, out)
    except TypeError:
        mujoco.mj_fullM(model, out, data.qM)
    return out
