"""meshcat marker geometry: lines, spheres, discs and animated arrows (world z up, metres)."""

from __future__ import annotations

from typing import Any

import numpy as np

HIDDEN_SCALE = 1e-4  # scale of an arrow with nothing to show (three.js dislikes exact zeros)


def material(colour: int, on_top: bool = False, opacity: float = 1.0) -> Any:
    """Lambert material; ``on_top`` draws it over everything (no depth test)."""
    import meshcat.geometry as mg

    if on_top:
        return mg.MeshLambertMaterial(color=colour, transparent=True, opacity=min(opacity, 0.95),
                                      depthTest=False)
    return mg.MeshLambertMaterial(color=colour, opacity=opacity)


def line(vis: Any, path: str, points: np.ndarray, colour: int, width: float = 2.0) -> None:
    """A polyline through ``points`` (N, 3)."""
    import meshcat.geometry as mg

    pts = np.asarray(points, dtype=np.float32).T.copy()
    if pts.shape[1] < 2:
        return
    vis[path].set_object(mg.Line(mg.PointsGeometry(pts),
                                 mg.LineBasicMaterial(color=colour, linewidth=width)))


def sphere(vis: Any, path: str, centre: np.ndarray, radius: float, colour: int,
           on_top: bool = False) -> None:
    """A sphere at ``centre``."""
    import meshcat.geometry as mg

    vis[path].set_object(mg.Sphere(float(radius)), material(colour, on_top))
    vis[path].set_transform(translation(centre))


def disc(vis: Any, path: str, centre: np.ndarray, radius: float, colour: int,
         thickness: float = 0.004) -> None:
    """A flat disc (z-axis cylinder) centred at ``centre``."""
    import meshcat.geometry as mg

    vis[path].set_object(mg.Cylinder(thickness, float(radius)), material(colour, opacity=0.8))
    T = translation(centre)
    T[:3, :3] = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # three.js y -> world z
    vis[path].set_transform(T)


def translation(p: np.ndarray | list[float]) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = np.asarray(p, float)
    return T


def rotation_y_to(v: np.ndarray) -> np.ndarray:
    """A rotation taking +y to the direction of ``v`` (identity for a zero vector)."""
    n = float(np.linalg.norm(v))
    if n < 1e-12:
        return np.eye(3)
    y = np.asarray(v, float) / n
    a = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, a)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    return np.column_stack([x, y, z])


def arrow(vis: Any, path: str, colour: int, radius: float, head: float = 0.18) -> None:
    """A unit-length arrow along +y of ``path`` (scale the node's y to set its length)."""
    import meshcat.geometry as mg

    mat = material(colour)
    vis[f"{path}/shaft"].set_object(mg.Cylinder(1.0 - head, radius), mat)
    vis[f"{path}/shaft"].set_transform(translation([0.0, 0.5 * (1.0 - head), 0.0]))
    vis[f"{path}/head"].set_object(mg.Cylinder(head, radiusTop=0.0, radiusBottom=2.2 * radius),
                                   mat)
    vis[f"{path}/head"].set_transform(translation([0.0, 1.0 - 0.5 * head, 0.0]))


def record_arrow(frame: Any, path: str, origin: np.ndarray, vec: np.ndarray) -> None:
    """One animation frame of an :func:`arrow` from ``origin`` along ``vec`` [m].

    Writes position, orientation and scale tracks; a (near) zero vector hides the arrow.
    """
    T = translation(origin)
    T[:3, :3] = rotation_y_to(vec)
    L = float(np.linalg.norm(vec))
    scale = [1.0, L, 1.0] if L > HIDDEN_SCALE else [HIDDEN_SCALE] * 3
    frame[path].set_transform(T)
    frame[path].set_property("scale", "vector3", scale)
