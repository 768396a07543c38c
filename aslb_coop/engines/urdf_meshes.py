"""The meshes of a URDF that MuJoCo can draw or collide: :class:`~aslb_coop.engines.mjcf.
VisualMesh` records (joint, placement, file, scale, colour) for the MJCF writer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from aslb_coop.engines.mjcf import VisualMesh

#: Mesh formats MuJoCo reads.
MESH_SUFFIXES = (".stl", ".obj", ".msh")


def urdf_visuals(model: pin.Model, urdf: str | Path,
                 kind: pin.GeometryType = pin.GeometryType.VISUAL) -> list[VisualMesh]:
    """The URDF's visual (or ``kind`` COLLISION) meshes that resolve to a file MuJoCo reads
    (others are left out); none when that geometry does not load."""
    import warnings

    from coop_common.meshcat.robot_layer import mesh_dirs

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            geom = pin.buildGeomFromUrdf(model, str(urdf), kind,
                                         package_dirs=mesh_dirs(Path(urdf)))
    except (RuntimeError, ValueError, OSError):
        return []
    out = []
    for o in geom.geometryObjects:
        f = Path(o.meshPath) if o.meshPath else None
        if f is None or f.suffix.lower() not in MESH_SUFFIXES or not f.is_file():
            continue
        colour = np.asarray(o.meshColor, dtype=float).reshape(-1)
        rgba = tuple(colour) if colour.size == 4 and np.any(colour[:3]) else (0.8, 0.8, 0.8, 1.0)
        out.append(VisualMesh(int(o.parentJoint), pin.SE3(o.placement), str(f.resolve()),
                              tuple(float(x) for x in np.ravel(o.meshScale)), rgba))
    return out


__all__ = ["MESH_SUFFIXES", "urdf_visuals"]
