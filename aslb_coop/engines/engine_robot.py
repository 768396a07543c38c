"""What both engines need of a robot (:class:`EngineRobot`), from its profile or a hook.

:func:`engine_robot` gives, for a robot name: the Pinocchio model whose coordinates are the
engines' state (the URDF with a free-flyer root, as :func:`aslb_coop.robots.loading.load_robot`
builds it), the actuated joints in torque order, the contact names, and two builders: the
simulator's :class:`~aslb_coop.simulate.model.SimModel` and the MJCF text. A robot with a hook
in :data:`HOOKS` (the ASLB, with its 5R loops) supplies its own; every other one is built from
its :mod:`aslb_coop.wbc.profile` by :func:`profiled_robot`:

* contacts: the profile's point contacts, each foot a sphere (:mod:`.foot_geometry`); the
  simulator's contact point is the bottom of the sphere in the standing posture (a point fixed
  on the foot), so the two engines touch the same ground ``z = ground_z`` at the same point
  when standing. A foot without collision geometry is its frame (the contact point), drawn in
  MuJoCo as a small sphere around it with the ground lowered by its radius (as the ASLB's).
  While walking, MuJoCo's sphere rolls (its contact moves r dtheta along the ground when the
  shank pitches by dtheta) and the simulator's point pivots, lying r (1 - cos dtheta) below
  the true bottom: 5 mm and 0.7 mm for Bolt's 16 mm feet at dtheta = 0.3 rad. A controller
  should use the same points (:func:`add_contact_frames`), not the foot frames;
* or the profile's surface contacts, each a flat rectangular sole (:mod:`.sole`): a box in
  MuJoCo, its four corners in the simulator; the posture is levelled so the soles are flat;
* every other link's collision meshes collide with the ground in MuJoCo (a fall onto a knee
  or the trunk is a contact); those of the links that carry a contact are replaced by it;
* torques: the profile's actuated joints and limits [N m]; both engines clamp to them;
* standing: the SRDF state pitched over the feet and lowered onto ``z = 0``
  (:mod:`.balance`).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, replace
from difflib import get_close_matches
from functools import lru_cache

import numpy as np
import pinocchio as pin

from aslb_coop.engines.balance import lower_to_ground, pitch_over_support
from aslb_coop.engines.foot_geometry import FootSphere, foot_spheres
from aslb_coop.engines.mjcf import (
    MjcfSettings,
    PointFoot,
    SoleFoot,
    VisualMesh,
    body_name,
    mjcf_from_model,
)
from aslb_coop.engines.sole import Sole, level_soles, make_sole, sole_corners_world
from aslb_coop.engines.urdf_meshes import urdf_visuals
from aslb_coop.errors import InputError
from aslb_coop.robots.catalog import available_robots
from aslb_coop.robots.loading import load_robot
from aslb_coop.simulate.model import SimModel, build_sim_model
from aslb_coop.wbc.profile import (
    PROFILES,
    RobotProfile,
    actuated_joints,
    check_profile,
    get_profile,
    srdf_path,
    srdf_state,
    torque_limits,
)

#: Robots with their own engine setup: name -> "module:function" returning an EngineRobot.
HOOKS: dict[str, str] = {"aslb": "aslb_coop.engines.aslb_robot:aslb_engine_robot"}

#: ``mjcf(settings, ground_z, foot_radius)``: MJCF text; settings carry mu and h.
MjcfBuilder = Callable[[MjcfSettings, float, "float | None"], str]


@dataclass(frozen=True)
class ContactPoint:
    """A foot: its ``sphere``, the parent ``joint`` of its frame and the simulator's contact
    point ``point`` [m] in that joint's frame."""

    sphere: FootSphere
    joint: int
    point: np.ndarray


@dataclass(frozen=True)
class EngineRobot:
    """A robot for the engines. ``model``: state coordinates (free-flyer root); ``actuated``:
    joints in torque order; ``contacts``: names; ``base``: the root body's name;
    ``sim_model(ground_z)`` and ``mjcf(settings, ground_z, foot_radius)``: the engines'
    models; ``torque_limit`` [N m] per actuated joint (None: the Pinocchio engine does not
    clamp, MuJoCo clamps at its ctrlrange); ``feet``, ``q_standing`` (contact points on
    z = 0): of a profiled robot."""

    name: str
    model: pin.Model
    actuated: tuple[str, ...]
    contacts: tuple[str, ...]
    base: str
    sim_model: Callable[[float], SimModel]
    mjcf: MjcfBuilder
    torque_limit: np.ndarray | None = None
    feet: tuple[ContactPoint, ...] = ()
    q_standing: np.ndarray | None = None
    soles: tuple[Sole, ...] = ()

    @property
    def nu(self) -> int:
        return len(self.actuated)

    def sim_points(self, contact: str) -> list[str]:
        """The simulator's point contacts of ``contact``: a sole's four corners, or itself."""
        for so in self.soles:
            if so.name == contact:
                return so.corner_names()
        return [contact]


@lru_cache(maxsize=16)
def engine_robot(name: str | RobotProfile) -> EngineRobot:
    """The engine setup of robot ``name`` (or of a profile, e.g. with the CLI's overrides);
    InputError (one line) for an unknown robot, one without a profile, or a profile the
    engines cannot model."""
    if isinstance(name, RobotProfile):
        return profiled_robot(name)
    if not isinstance(name, str) or not name:
        raise InputError(f"engine: robot must be a name or a profile, got {name!r}")
    if name in HOOKS:
        module, func = HOOKS[name].split(":")
        return getattr(importlib.import_module(module), func)()
    if name not in PROFILES:
        known = ", ".join(sorted(set(PROFILES) | set(HOOKS)))
        near = get_close_matches(name, sorted(set(PROFILES) | set(HOOKS)), n=1)
        hint = f"; did you mean {near[0]}?" if near else ""
        what = ("has no whole-body profile" if name in {e.name for e in available_robots()}
                else "is not a known robot")
        raise InputError(f"engine: robot '{name}' {what} (robots with a profile: {known})"
                         f"{hint}")
    return profiled_robot(name)


def _world_centres(model: pin.Model, spheres: list[FootSphere]):
    data = model.createData()
    ids = [model.getFrameId(s.frame) for s in spheres]

    def centres(q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, q)
        return np.array([data.oMf[f].act(s.centre) for f, s in zip(ids, spheres, strict=True)])

    return centres


def _contact_points(model: pin.Model, q: np.ndarray,
                    spheres: list[FootSphere]) -> list[ContactPoint]:
    """Bottom of each real foot sphere at q (the frame for a stand-in), in its joint frame."""
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    out = []
    for s in spheres:
        fr = model.frames[model.getFrameId(s.frame)]
        centre = data.oMf[model.getFrameId(s.frame)].act(s.centre)
        world = centre - np.array([0.0, 0.0, s.radius]) if s.from_geometry else centre
        out.append(ContactPoint(s, int(fr.parentJoint),
                                data.oMi[fr.parentJoint].actInv(world)))
    return out


def add_contact_frames(model: pin.Model, feet: tuple[ContactPoint, ...] | list[ContactPoint]
                       ) -> dict[str, int]:
    """Add to ``model`` (in place) one frame ``contact_<name>`` per foot at its contact point
    (axes of the parent joint); returns name -> frame id. The model must have the joints of
    the one the feet were made for (e.g. ``load_robot(name).model``)."""
    out = {}
    for f in feet:
        frame = f"contact_{f.sphere.name}"
        if model.existFrame(frame):
            out[f.sphere.name] = int(model.getFrameId(frame))
            continue
        out[f.sphere.name] = int(model.addFrame(pin.Frame(
            frame, int(f.joint), pin.SE3(np.eye(3), np.array(f.point)), pin.FrameType.OP_FRAME)))
    return out


def profiled_robot(profile: str | RobotProfile) -> EngineRobot:
    """The :class:`EngineRobot` of a :mod:`aslb_coop.wbc.profile` profile (or its name)."""
    prof = get_profile(profile) if isinstance(profile, str) else profile
    name = prof.name
    loaded = load_robot(prof.robot, fixed_base=False)
    model = loaded.model
    check_profile(prof, model)
    surface = [c for c in prof.contacts if c.kind != "point"]
    if surface and len(surface) != len(prof.contacts):
        raise InputError(f"engine: robot '{name}' mixes point and surface contacts")
    actuated = tuple(actuated_joints(prof, model))
    limits = torque_limits(prof, model, list(actuated))
    path = srdf_path(prof)
    q0 = srdf_state(path, model, prof.state) if path is not None and prof.state else \
        pin.neutral(model)
    data = model.createData()
    feet: list[ContactPoint] = []
    soles = [make_sole(model, c.name, c.frame, c.half_length, c.half_width) for c in surface]
    if soles:
        q_bal = level_soles(model, q0, soles)
        pin.forwardKinematics(model, data, q_bal)
        lowest = min(float(sole_corners_world(model, data, so)[:, 2].min()) for so in soles)
    else:
        spheres = foot_spheres(model, loaded.path, [(c.name, c.frame) for c in prof.contacts])
        if len({s.from_geometry for s in spheres}) > 1:
            raise InputError(f"engine: robot '{name}' mixes feet with and without collision "
                             "geometry; the ground plane cannot suit both")
        q_bal = pitch_over_support(model, q0, _world_centres(model, spheres))
        feet = _contact_points(model, q_bal, spheres)
        pin.forwardKinematics(model, data, q_bal)
        lowest = min(float(data.oMi[f.joint].act(f.point)[2]) for f in feet)
    q_stand = lower_to_ground(q_bal, lowest, 0.0)
    visuals = tuple(urdf_visuals(model, loaded.path))
    foot_joints = {int(model.frames[model.getFrameId(c.frame)].parentJoint)
                   for c in prof.contacts}
    links = tuple(m for m in urdf_visuals(model, loaded.path, pin.GeometryType.COLLISION)
                  if m.joint not in foot_joints)

    def sim_model(ground_z: float) -> SimModel:
        m = pin.Model(model)
        if soles:
            corners = {k: (so.joint, pin.SE3(np.eye(3), c)) for so in soles
                       for k, c in zip(so.corner_names(), so.corners_joint(), strict=True)}
            return build_sim_model(m, [], corners, list(actuated), ground_z)
        ids = add_contact_frames(m, feet)
        spec = {k: m.frames[i].name for k, i in ids.items()}
        return build_sim_model(m, [], spec, list(actuated), ground_z)

    def mjcf(settings: MjcfSettings, ground_z: float, foot_radius: float | None) -> str:
        if foot_radius is not None:
            raise InputError(f"engine: robot '{name}' takes its foot radius from its URDF")
        return robot_mjcf(model, feet, actuated, limits, settings, ground_z, name, visuals,
                          tuple(soles), links)

    return EngineRobot(name, model, actuated, tuple(prof.contact_names()),
                       body_name(model, 1), sim_model, mjcf, limits, tuple(feet), q_stand,
                       tuple(soles))


def robot_mjcf(model: pin.Model, feet: list[ContactPoint] | tuple[ContactPoint, ...],
               actuated: tuple[str, ...], limits: np.ndarray, settings: MjcfSettings,
               ground_z: float, name: str, visuals: tuple[VisualMesh, ...] = (),
               soles: tuple[Sole, ...] = (), links: tuple[VisualMesh, ...] = ()) -> str:
    """MJCF of a profiled robot: a sphere per foot at its centre or a box per sole, motors
    clamped at ``limits`` [N m], the plane at ``ground_z`` (one radius lower for stand-in
    spheres), the ``visuals`` drawn (no collisions), the ``links`` colliding with the
    ground."""
    m = pin.Model(model)
    for jn, lim in zip(actuated, limits, strict=True):
        m.effortLimit[m.joints[m.getJointId(jn)].idx_v] = float(lim)
    points = []
    for f in feet:
        sph = f.sphere
        fr = m.frames[m.getFrameId(sph.frame)]
        place = fr.placement * pin.SE3(np.eye(3), sph.centre)
        fid = m.addFrame(pin.Frame(f"_mj_foot_{sph.name}", int(fr.parentJoint), place,
                                   pin.FrameType.OP_FRAME))
        points.append(PointFoot(sph.name, m.frames[fid].name, float(sph.radius)))
    boxes = []
    for so in soles:
        fid = m.addFrame(pin.Frame(f"_mj_sole_{so.name}", so.joint, so.placement,
                                   pin.FrameType.OP_FRAME))
        boxes.append(SoleFoot(so.name, m.frames[fid].name, so.half_length, so.half_width))
    drop = 0.0 if all(f.sphere.from_geometry for f in feet) else feet[0].sphere.radius
    s = replace(settings, ground_z=float(ground_z) - drop)
    return mjcf_from_model(m, [], points, list(actuated), s, name=name, visuals=visuals,
                           soles=boxes, collisions=links)


__all__ = ["HOOKS", "ContactPoint", "EngineRobot", "add_contact_frames", "engine_robot",
           "profiled_robot", "robot_mjcf"]
