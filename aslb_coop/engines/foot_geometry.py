"""Point feet as spheres, sized from a URDF's foot collision geometry.

A point contact of a robot profile names a frame. What touches the ground is the foot's
collision body around it: a ``<sphere>`` (its radius and centre) or a mesh (modelled by the
sphere of its bounding box: centre = box centre, radius = the largest half extent [m]). A
foot without collision geometry is the frame itself, drawn as a small sphere centred on it
(:data:`DEFAULT_RADIUS`, the ASLB's convention).

Bolt's ``FR_FOOT``/``FL_FOOT`` carry ``bolt_foot.stl``: a sphere of radius 16 mm, cut flat at
y = +-8.25 mm, centred on the frame (box +-16 x +-8.25 x +-16 mm). The frame is the centre of
the foot, not its tip.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from aslb_coop.errors import InputError

#: Radius [m] of the sphere drawn for a foot without collision geometry.
DEFAULT_RADIUS = 0.002


@dataclass(frozen=True)
class FootSphere:
    """The sphere of contact ``name`` at ``frame``: ``centre`` [m] in the frame, ``radius`` [m],
    ``source`` (where the size comes from); ``from_geometry``: the sphere is the foot's real
    collision body (else a stand-in drawn around the frame, which is the contact point)."""

    name: str
    frame: str
    centre: np.ndarray
    radius: float
    source: str
    from_geometry: bool


def _collision_model(model: pin.Model, urdf: Path):
    """The URDF's collision geometry, or None when it does not load (missing meshes)."""
    from coop_common.meshcat.robot_layer import mesh_dirs

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION,
                                         package_dirs=mesh_dirs(urdf))
    except (RuntimeError, ValueError, OSError):
        return None


def _vertices(geom) -> np.ndarray | None:
    """Vertices [m] of a collision object in its own frame (a sphere: its box corners)."""
    import coal

    shape = geom.geometry
    if isinstance(shape, coal.Sphere):
        r = float(shape.radius)
        return np.array([[sx * r, sy * r, sz * r] for sx in (-1, 1) for sy in (-1, 1)
                         for sz in (-1, 1)])
    verts = getattr(shape, "vertices", None)
    if callable(verts):
        v = np.asarray(verts(), dtype=float).reshape(-1, 3)
        return v if v.size else None
    return None


def foot_sphere(model: pin.Model, geom_model, name: str, frame: str) -> FootSphere:
    """The sphere of one contact (see the module docstring)."""
    if not model.existFrame(frame):
        raise InputError(f"foot '{name}': frame '{frame}' does not exist in the model")
    fid = model.getFrameId(frame)
    fr = model.frames[fid]
    objs = [] if geom_model is None else [
        o for o in geom_model.geometryObjects
        if o.parentFrame == fid or (o.parentJoint == fr.parentJoint
                                    and model.frames[o.parentFrame].name == frame)]
    for o in objs:
        v = _vertices(o)
        if v is None:
            continue
        to_frame = fr.placement.inverse() * o.placement      # geometry -> contact frame
        pts = v @ to_frame.rotation.T + to_frame.translation
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        radius = float(np.max(hi - lo) / 2.0)
        if radius > 0.0:
            return FootSphere(name, frame, (lo + hi) / 2.0, radius,
                              f"URDF collision of '{frame}' (bounding box)", True)
    return FootSphere(name, frame, np.zeros(3), DEFAULT_RADIUS, "default (no collision)", False)


def foot_spheres(model: pin.Model, urdf: Path | None,
                 contacts: Sequence[tuple[str, str]]) -> list[FootSphere]:
    """One sphere per (name, frame) contact, from the collision geometry of ``urdf``."""
    geom = _collision_model(model, Path(urdf)) if urdf is not None else None
    return [foot_sphere(model, geom, name, frame) for name, frame in contacts]


__all__ = ["DEFAULT_RADIUS", "FootSphere", "foot_sphere", "foot_spheres"]
