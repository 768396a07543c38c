"""URDF -> MJCF: a MuJoCo model with the same rigid-body dynamics as a Pinocchio tree model.

One MJCF body per Pinocchio joint, nested as the kinematic tree, placed by the joint
placements; its inertial is the Pinocchio body inertia (fixed links already merged: mass, CoM,
full rotational inertia at the CoM, ``fullinertia``), so ``mj_fullM`` equals ``crba`` up to the
free-joint velocity convention. A free root becomes a ``<freejoint>`` at the root body origin.
Revolute and prismatic joints keep their axes, ranges, armature and viscous damping (zero when
the model has none). Loop closures (pairs of frames that must coincide) become site-based
``<equality><connect>`` constraints; point feet become small spheres (condim 3, pyramidal
cone) that collide with the ground plane only; the actuated joints get plain motors (gear 1,
``ctrlrange`` = the effort limit), so ``ctrl`` is the joint torque [N m]. Optional
:class:`VisualMesh` es (the URDF's visual meshes) are drawn massless and collide with nothing
(group 2). Flat feet are :class:`SoleFoot` boxes (bottom face = the sole); optional
``collisions`` (the links' collision meshes, massless, group 3) collide with the ground only,
like the feet (no self-collision), so that a fall onto a link is a contact. A non-flat
``settings.terrain`` (:mod:`.terrain`) replaces the ground plane by a height field: the
terrain sampled on a grid of ``hfield_spacing`` over ``hfield_box`` (MuJoCo interpolates
linearly between the nodes), at ``ground_z`` plus the terrain's height.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import pinocchio as pin

from aslb_coop.engines.terrain import Terrain
from aslb_coop.errors import InputError

_AXES = {"RX": (1.0, 0.0, 0.0), "RY": (0.0, 1.0, 0.0), "RZ": (0.0, 0.0, 1.0),
         "PX": (1.0, 0.0, 0.0), "PY": (0.0, 1.0, 0.0), "PZ": (0.0, 0.0, 1.0)}
_BIG = 1e300


@dataclass(frozen=True)
class PointFoot:
    """A contact point: ``frame`` of the model (its parent body and local position) and the
    sphere ``radius`` [m] modelling it."""

    name: str
    frame: str
    radius: float = 0.002


@dataclass(frozen=True)
class SoleFoot:
    """A flat sole: a box on ``frame`` (z the sole normal, origin at the sole centre) whose
    bottom face is the sole rectangle, half length (frame x) / half width (y) and
    ``thickness`` [m]."""

    name: str
    frame: str
    half_length: float
    half_width: float
    thickness: float = 0.01


@dataclass(frozen=True)
class VisualMesh:
    """A mesh file drawn on the body of ``joint`` at ``placement`` (in the joint frame), file
    units times ``scale``; ``rgba`` colour. For views only."""

    joint: int
    placement: pin.SE3
    file: str
    scale: tuple[float, ...] = (1.0, 1.0, 1.0)
    rgba: tuple[float, ...] = (0.8, 0.8, 0.8, 1.0)


@dataclass(frozen=True)
class MjcfSettings:
    """Physics options written into the MJCF (MuJoCo units).

    h [s]: time step; mu [-]: Coulomb friction of feet and ground (the max is used);
    contact_solref = (time constant [s], damping ratio [-]) and contact_solimp (impedance
    d0, dwidth, width [m], midpoint, power) of the foot contacts (also set on the ground, since
    MuJoCo averages the two geoms' values); closure_solref/solimp of the connect constraints;
    noslip_iterations: post-solve friction projection (0: off); ground_z [m]: height of the
    ground plane; torque_limit [N m]: motor ctrlrange when the model has no finite effort
    limit; visual_radius [m]: capsules drawn from each body to its child joints, closure
    points and feet (massless, no collisions; 0: none)."""

    h: float = 1e-3
    mu: float = 0.7
    integrator: str = "implicitfast"
    cone: str = "pyramidal"
    solver: str = "Newton"
    iterations: int = 100
    tolerance: float = 1e-10
    ls_iterations: int = 50
    noslip_iterations: int = 10
    impratio: float = 1.0
    contact_solref: tuple[float, float] = (0.005, 1.0)
    contact_solimp: tuple[float, ...] = (0.99, 0.999, 0.001, 0.5, 2.0)
    closure_solref: tuple[float, float] = (0.002, 1.0)
    closure_solimp: tuple[float, ...] = (0.999, 0.9999, 0.001, 0.5, 2.0)
    ground_z: float = 0.0
    torque_limit: float = 12.0
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    visual_radius: float = 0.006
    terrain: Terrain | None = None
    hfield_spacing: float = 0.01
    hfield_box: tuple[float, float, float, float] = (-1.0, 3.0, -1.5, 1.5)


def _f(x) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(x))


def _pose(m: pin.SE3) -> str:
    quat = pin.Quaternion(m.rotation)
    return f'pos="{_f(m.translation)}" quat="{_f([quat.w, quat.x, quat.y, quat.z])}"'


def hfield_grid(s: MjcfSettings, terrain: Terrain) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
    """The height field's node coordinates x (ncol,), y (nrow,) [m] and the heights of
    ``terrain`` (nrow, ncol) [m] at them (row i at y[i], increasing)."""
    x0, x1, y0, y1 = s.hfield_box
    nx = int(round((x1 - x0) / s.hfield_spacing)) + 1
    ny = int(round((y1 - y0) / s.hfield_spacing)) + 1
    x, y = np.linspace(x0, x1, nx), np.linspace(y0, y1, ny)
    return x, y, terrain.height(x[None, :], y[:, None])


def _ground_xml(s: MjcfSettings) -> tuple[list[str], str]:
    """(asset lines, ground geom) of the settings' ground: a plane, or the terrain's height
    field (MuJoCo's elevation rows run from the largest y down, values scaled to [0, 1])."""
    contact = (f'contype="0" conaffinity="1" condim="3" friction="{s.mu!r} 0 0" '
               f'solref="{_f(s.contact_solref)}" solimp="{_f(s.contact_solimp)}"')
    if s.terrain is None or s.terrain.flat:
        return [], (f'<geom name="ground" type="plane" size="0 0 1" pos="0 0 {s.ground_z!r}" '
                    f'{contact}/>')
    x, y, z = hfield_grid(s, s.terrain)
    lo, hi = float(z.min()), float(z.max())
    span = max(hi - lo, 1e-9)
    elev = " ".join(f"{v:.7g}" for v in ((z[::-1] - lo) / span).ravel())
    size = [(x[-1] - x[0]) / 2, (y[-1] - y[0]) / 2, span, 0.1]
    asset = (f'<hfield name="terrain" nrow="{y.size}" ncol="{x.size}" size="{_f(size)}" '
             f'elevation="{elev}"/>')
    pos = [(x[0] + x[-1]) / 2, (y[0] + y[-1]) / 2, s.ground_z + lo]
    return [asset], f'<geom name="ground" type="hfield" hfield="terrain" pos="{_f(pos)}" ' \
        f'{contact}/>'


def body_name(model: pin.Model, j: int) -> str:
    """The link attached at joint ``j`` (first BODY frame with identity placement), else the
    joint name."""
    for f in model.frames:
        if f.parentJoint == j and f.type == pin.FrameType.BODY and f.placement.isIdentity():
            return f.name
    return model.names[j]


def _joint_xml(model: pin.Model, j: int) -> str:
    jm = model.joints[j]
    kind = jm.shortname().replace("JointModel", "")
    name = quoteattr(model.names[j])
    if kind == "FreeFlyer":
        return f"<freejoint name={name}/>"
    if kind in _AXES or kind in ("RevoluteUnaligned", "PrismaticUnaligned"):
        axis = _AXES[kind] if kind in _AXES else np.asarray(jm.extract().axis)
        mtype = "slide" if kind.startswith("P") else "hinge"
    else:
        raise InputError(f"MJCF: joint '{model.names[j]}' of type {kind} is not supported "
                         "(revolute, prismatic or a free root)")
    iq, iv = jm.idx_q, jm.idx_v
    lo, hi = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
    rng = f' range="{_f([lo, hi])}"' if abs(lo) < _BIG and abs(hi) < _BIG and lo < hi else ""
    arm, damp = float(model.armature[iv]), float(model.damping[iv])
    extra = (f' armature="{arm!r}"' if arm else "") + (f' damping="{damp!r}"' if damp else "")
    return f'<joint name={name} type="{mtype}" axis="{_f(axis)}"{rng}{extra}/>'


def _inertial_xml(model: pin.Model, j: int) -> str:
    ine = model.inertias[j]
    im = np.asarray(ine.inertia)
    full = [im[0, 0], im[1, 1], im[2, 2], im[0, 1], im[0, 2], im[1, 2]]
    return (f'<inertial pos="{_f(ine.lever)}" mass="{float(ine.mass)!r}" '
            f'fullinertia="{_f(full)}"/>')


def _frame(model: pin.Model, name: str) -> tuple[int, pin.SE3]:
    if not model.existFrame(name):
        raise InputError(f"MJCF: frame '{name}' not in the model")
    fr = model.frames[model.getFrameId(name)]
    return int(fr.parentJoint), fr.placement


def mjcf_from_model(model: pin.Model, closures: Sequence[tuple[str, str]],
                    feet: Sequence[PointFoot], actuated: Sequence[str],
                    settings: MjcfSettings | None = None, name: str = "robot",
                    visuals: Sequence[VisualMesh] = (), soles: Sequence[SoleFoot] = (),
                    collisions: Sequence[VisualMesh] = ()) -> str:
    """MJCF text of ``model`` with loop ``closures`` (pairs of frame names), point ``feet``,
    flat ``soles``, motors on the ``actuated`` joints (in ``ctrl`` order), ``visuals`` and
    link ``collisions`` (meshes colliding with the ground)."""
    s = settings or MjcfSettings()
    attached: dict[int, list[str]] = {}
    assets: dict[tuple[str, tuple[float, ...]], str] = {}
    for group, meshes in ((2, visuals), (3, collisions)):
        for vm in meshes:
            key = (str(vm.file), tuple(float(x) for x in vm.scale))
            mesh = assets.setdefault(key, f"mesh{len(assets)}")
            hit = ' contype="1" conaffinity="0" condim="3"' if group == 3 else ""
            attached.setdefault(int(vm.joint), []).append(
                f'<geom type="mesh" mesh="{mesh}" {_pose(vm.placement)} group="{group}"'
                f'{hit} rgba="{_f(vm.rgba)}"/>')
    for so in soles:
        j, place = _frame(model, so.frame)
        box = place * pin.SE3(np.eye(3), np.array([0.0, 0.0, so.thickness / 2.0]))
        attached.setdefault(j, []).append(
            f'<geom name={quoteattr(so.name)} type="box" '
            f'size="{_f([so.half_length, so.half_width, so.thickness / 2.0])}" {_pose(box)} '
            f'contype="1" conaffinity="0" condim="3" friction="{s.mu!r} 0 0" '
            f'solref="{_f(s.contact_solref)}" solimp="{_f(s.contact_solimp)}"/>')
    for k, pair in enumerate(closures):
        for side, fname in zip("ab", pair, strict=True):
            j, place = _frame(model, fname)
            attached.setdefault(j, []).append(
                f'<site name="closure{k}_{side}" pos="{_f(place.translation)}" size="0.003"/>')
    for ft in feet:
        j, place = _frame(model, ft.frame)
        attached.setdefault(j, []).append(
            f'<geom name={quoteattr(ft.name)} type="sphere" size="{float(ft.radius)!r}" '
            f'pos="{_f(place.translation)}" contype="1" conaffinity="0" condim="3" '
            f'friction="{s.mu!r} 0 0" solref="{_f(s.contact_solref)}" '
            f'solimp="{_f(s.contact_solimp)}"/>')
    children: dict[int, list[int]] = {}
    for j in range(1, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)

    ends: dict[int, list[np.ndarray]] = {}
    for j in range(2, model.njoints):
        ends.setdefault(int(model.parents[j]), []).append(model.jointPlacements[j].translation)
    for fname in [f for pair in closures for f in pair] + [ft.frame for ft in feet] + \
            [so.frame for so in soles]:
        j, place = _frame(model, fname)
        ends.setdefault(j, []).append(place.translation)

    def body(j: int, indent: str) -> list[str]:
        place = model.jointPlacements[j]
        out = [f"{indent}<body name={quoteattr(body_name(model, j))} {_pose(place)}>",
               f"{indent}  {_joint_xml(model, j)}", f"{indent}  {_inertial_xml(model, j)}"]
        out += [f"{indent}  {x}" for x in attached.get(j, [])]
        if s.visual_radius > 0:   # massless, non-colliding sticks to the child joints and sites
            out += [f'{indent}  <geom type="capsule" size="{s.visual_radius!r}" '
                    f'fromto="0 0 0 {_f(p)}" group="1" rgba="0.7 0.7 0.75 1"/>'
                    for p in ends.get(j, []) if np.linalg.norm(p) > 1e-9]
        for c in children.get(j, []):
            out += body(c, indent + "  ")
        return out + [f"{indent}</body>"]

    lines = [f"<mujoco model={quoteattr(name)}>",
             '  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>',
             f'  <option timestep="{s.h!r}" integrator="{s.integrator}" cone="{s.cone}" '
             f'solver="{s.solver}" iterations="{s.iterations}" tolerance="{s.tolerance!r}" '
             f'ls_iterations="{s.ls_iterations}" noslip_iterations="{s.noslip_iterations}" '
             f'impratio="{s.impratio!r}" gravity="{_f(s.gravity)}"/>',
             '  <default><geom contype="0" conaffinity="0"/></default>']
    ground_assets, ground = _ground_xml(s)
    if assets or ground_assets:
        lines.append("  <asset>")
        lines += [f'    <mesh name="{mesh}" file={quoteattr(f)} scale="{_f(sc)}"/>'
                  for (f, sc), mesh in assets.items()]
        lines += [f"    {a}" for a in ground_assets]
        lines.append("  </asset>")
    lines += ["  <worldbody>", f"    {ground}"]
    for j in children.get(0, []):
        lines += body(j, "    ")
    lines.append("  </worldbody>")
    if closures:
        lines.append("  <equality>")
        lines += [f'    <connect name="closure{k}" site1="closure{k}_a" site2="closure{k}_b" '
                  f'solref="{_f(s.closure_solref)}" solimp="{_f(s.closure_solimp)}"/>'
                  for k in range(len(closures))]
        lines.append("  </equality>")
    if actuated:
        lines.append("  <actuator>")
        for jn in actuated:
            if not model.existJointName(jn):
                raise InputError(f"MJCF: actuated joint '{jn}' not in the model")
            lim = float(model.effortLimit[model.joints[model.getJointId(jn)].idx_v])
            lim = lim if 0.0 < lim < _BIG else s.torque_limit
            lines.append(f'    <motor name={quoteattr(jn)} joint={quoteattr(jn)} gear="1" '
                         f'ctrlrange="{_f([-lim, lim])}"/>')
        lines.append("  </actuator>")
    lines.append("</mujoco>")
    return "\n".join(lines) + "\n"


def mjcf_from_urdf(urdf_text: str, closures: Sequence[tuple[str, str]],
                   feet: Sequence[PointFoot], actuated: Sequence[str],
                   settings: MjcfSettings | None = None) -> str:
    """MJCF text of a URDF (free-floating root) with its closures, feet and motors."""
    try:
        model = pin.buildModelFromXML(urdf_text, pin.JointModelFreeFlyer())
    except (RuntimeError, ValueError) as err:
        raise InputError(f"MJCF: cannot parse the URDF: {err}") from None
    return mjcf_from_model(model, closures, feet, actuated, settings, name=model.name)


def write_mjcf(path: str | Path, text: str) -> Path:
    """Write MJCF ``text`` to ``path`` (parent folders created); returns the path."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(text)
    return p
