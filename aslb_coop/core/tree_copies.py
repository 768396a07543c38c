"""Working copies of tree agents for the distributed solver: moved roots, ABA regulariser.

Pure helpers of :class:`aslb_coop.core.distributed.DistributedSolver`: a child agent's copy has
its free-flyer root moved to its parent joint's frame and a small rotational inertia on it, so
that ``pinocchio.aba`` can drive the root to a prescribed acceleration.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv


def local_gravity(quat_xyzw, g: np.ndarray) -> np.ndarray:
    """``[R^T g; 0]`` for the rotation of a unit quaternion ``[x, y, z, w]`` [m/s^2]."""
    x, y, z, w = quat_xyzw
    gx, gy, gz = g
    # R^T g = g + 2 w (g x u) + 2 u x (u x g), u = (x, y, z)
    cx, cy, cz = y * gz - z * gy, z * gx - x * gz, x * gy - y * gx  # u x g
    return np.array([gx - 2 * w * cx + 2 * (y * cz - z * cy),
                     gy - 2 * w * cy + 2 * (z * cx - x * cz),
                     gz - 2 * w * cz + 2 * (x * cy - y * cx), 0.0, 0.0, 0.0])


def slice_runs(dst, src) -> list[tuple[slice, slice]]:
    """``x[dst] = y[src]`` as a few slice copies (runs where both indices step by one)."""
    dst, src = np.asarray(dst, int), np.asarray(src, int)
    out: list[tuple[slice, slice]] = []
    i = 0
    while i < len(dst):
        j = i + 1
        while j < len(dst) and dst[j] == dst[j - 1] + 1 and src[j] == src[j - 1] + 1:
            j += 1
        out.append((slice(int(dst[i]), int(dst[j - 1]) + 1),
                    slice(int(src[i]), int(src[j - 1]) + 1)))
        i = j
    return out


def spd_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a^-1 b`` for a small symmetric positive definite ``a`` (LAPACK ``dposv``)."""
    _, x, info = dposv(a, b)
    return x if info == 0 else np.linalg.solve(a, b)


def linear_map_matrix(fn, placement: pin.SE3, cls) -> np.ndarray:
    """6x6 matrix of the linear map ``x -> fn(placement, cls(x)).vector``."""
    return np.column_stack([fn(placement, cls(e)).vector for e in np.eye(6)])


def child_model(model: pin.Model, placement: pin.SE3) -> pin.Model:
    """Copy with the free-flyer root moved from the interface frame to the parent joint frame."""
    m = pin.Model(model)
    for j in range(2, m.njoints):
        if m.parents[j] == 1:
            m.jointPlacements[j] = placement * m.jointPlacements[j]
    m.inertias[1] = placement.act(m.inertias[1])
    return m


def root_regulariser(m: pin.Model) -> tuple[pin.Inertia, float]:
    """Isotropic rotational inertia (plus a mass if needed) making the root ABA-invertible."""
    d = m.createData()
    pin.aba(m, d, pin.neutral(m), np.zeros(m.nv), np.zeros(m.nv))
    ia = np.array(d.Yaba[1])
    scale = max(float(np.trace(ia[3:, 3:])) / 3.0, 1e-9)
    ine = pin.Inertia(0.0, np.zeros(3), scale * np.eye(3))
    ev = np.linalg.eigvalsh(ia + ine.matrix())
    if ev[0] <= 1e-6 * ev[-1]:  # null mode without rotation (prismatic cut): add a mass
        mass = max(float(np.trace(ia[:3, :3])) / 3.0, 1e-9)
        ine = pin.Inertia(mass, np.zeros(3), scale * np.eye(3))
        return ine, mass
    return ine, 0.0
