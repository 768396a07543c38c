"""Replay a docking run (``dock.npz``, format ``uav-ugv-dock/1``) as a self-contained page.

Shows the quadcopter and the rover (urdf/quadcopter.urdf, urdf/rover.urdf), both trajectories
as lines (the quadcopter's coloured by controller phase: NMPC+LMPC before ``switch_time``, LMPC
alone after), the docking point (its trail and a moving marker) and the NMPC -> LMPC switch
(a sphere where the quadcopter was at ``switch_time``).

Conventions: the npz is NED, z DOWN, body FRD (``uav_ugv.vehicles.models``).  meshcat is z UP, so
every pose is mapped with ``Rx(pi)`` = diag(1, -1, -1): a point x of the FRD-authored URDF geometry
sits at p_ned + R_ned x in NED, i.e. at Rx(pi) p_ned + Rx(pi) R_ned x in z-up, so the meshcat
placement is (R_up, p_up) = (Rx(pi) R_ned, Rx(pi) p_ned) (a proper rotation: det Rx(pi) = 1). The
rover pose is (px, py, psi) on the ground (NED z = 0).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uav_ugv.errors import ResultFormatError

DOCK_FORMAT = "uav-ugv-dock/1"
DOCK_KEYS = {"t": 1, "quad_state": 2, "rover_state": 2, "dock_point": 2}
FPS = 30
QUAD_COLOUR = 0x4363D8
ROVER_COLOUR = 0x3CB44B
NMPC_COLOUR = 0xF58231
LMPC_COLOUR = 0x911EB4
ROVER_PATH_COLOUR = 0x2E7D32
DOCK_COLOUR = 0xE6194B
SWITCH_COLOUR = 0xFFD700
HEADING_COLOUR = 0x444444
BEACON_SCENE_M = 5.0
HEADING_ARROWS = 12  # body-forward arrows along the quadcopter's path (paper Fig. 21)
Y_TO_X = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # rotation, e_y -> e_x
FLIP = np.diag([1.0, -1.0, -1.0])  # Rx(pi): NED <-> z-up


def ned_to_up(p: np.ndarray) -> np.ndarray:
    """Points (..., 3) from NED (z down) to meshcat's z-up world."""
    return np.asarray(p, float) @ FLIP.T


def pose_up(p_ned: np.ndarray, R_ned: np.ndarray) -> np.ndarray:
    """4x4 z-up placement of a body at ``p_ned`` with attitude ``R_ned`` (FRD body -> NED)."""
    T = np.eye(4)
    T[:3, :3] = FLIP @ R_ned
    T[:3, 3] = FLIP @ p_ned
    return T


def load_dock(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of a docking result; ResultFormatError for anything else."""
    from coop_common.meshcat.npz_input import load_result

    z = load_result(path, DOCK_FORMAT, DOCK_KEYS, error=ResultFormatError)
    K = z["t"].shape[0]
    if K == 0:
        raise ResultFormatError(f"cannot replay '{path}': the run has no samples")
    shapes = {"quad_state": 12, "rover_state": 5, "dock_point": 3}
    for key, n in shapes.items():
        if z[key].shape != (K, n):
            raise ResultFormatError(f"cannot replay '{path}': '{key}' has shape "
                                    f"{z[key].shape}, expected ({K}, {n})")
    return z


def switch_time(z: dict[str, np.ndarray]) -> float | None:
    """NMPC -> LMPC switch time [s], or None (LMPC only / never switched)."""
    if "switch_time" not in z:
        return None
    s = float(np.asarray(z["switch_time"], float).reshape(-1)[0])
    if not np.isfinite(s) or s < float(z["t"][0]) or s > float(z["t"][-1]):
        return None
    return s


def lmpc_only(z: dict[str, np.ndarray]) -> np.ndarray:
    """Per sample: True where the LMPC runs alone (``mode`` 1 or 'lmpc...'), False where the
    NMPC plans and the LMPC tracks (``mode`` 0 or 'nmpc...'); without ``mode``, from
    ``switch_time`` (LMPC alone from the switch on, throughout if there is none)."""
    t = z["t"]
    mode = z.get("mode")
    if mode is not None and mode.shape == t.shape:
        if mode.dtype.kind in "iub":
            return mode.astype(int) == 1
        if mode.dtype.kind in "US":
            return np.char.startswith(np.char.lower(mode.astype(str)), "l")
    ts = switch_time(z)
    return np.ones(t.shape, bool) if ts is None else t >= ts


def phase_runs(flags: np.ndarray) -> list[tuple[int, int, bool]]:
    """Maximal runs (start, stop inclusive, flag) of equal ``flags``; adjacent runs share their
    boundary sample so the drawn polyline has no gap."""
    runs, start = [], 0
    for k in range(1, len(flags) + 1):
        if k == len(flags) or flags[k] != flags[start]:
            runs.append((start, min(k, len(flags) - 1), bool(flags[start])))
            start = k
    return runs


def _body(vis, urdf: Path, root: str, colour: int):
    import pinocchio as pin

    from coop_common.meshcat.robot_layer import RobotLayer, rgba, visual_geometry

    model = pin.buildModelFromUrdf(str(urdf))
    geom, _ = visual_geometry(model, urdf)
    layer = RobotLayer(vis, model, geom, root, [rgba(colour)] * geom.ngeoms)
    layer.display(pin.neutral(model))
    return layer


def build_dock_scene(z: dict[str, np.ndarray], title: str = "UAV-UGV docking", scene=None):
    """A :class:`coop_common.meshcat.scene.Scene` replaying the docking arrays ``z``."""
    import meshcat.animation as ma

    from coop_common.meshcat.markers import arrow, line, sphere
    from coop_common.meshcat.npz_input import frame_indices
    from coop_common.meshcat.scene import LOOP_REPETITIONS, Scene, frame_scene
    from uav_ugv.vehicles.models import rot_zyx
    from uav_ugv.vehicles.params import URDF_DIR

    scene = Scene.offline(title=title) if scene is None else scene
    vis = scene.vis
    _body(vis, URDF_DIR / "quadcopter.urdf", "quad", QUAD_COLOUR)
    _body(vis, URDF_DIR / "rover.urdf", "rover", ROVER_COLOUR)
    t, xq, xr = z["t"], z["quad_state"], z["rover_state"]
    quad_up = ned_to_up(xq[:, :3])
    rover_up = ned_to_up(np.column_stack([xr[:, 0], xr[:, 1], np.zeros(len(t))]))
    dock_up = ned_to_up(z["dock_point"])
    ts = switch_time(z)
    k_sw = int(np.searchsorted(t, ts)) if ts is not None else len(t)
    for n, (a, b, alone) in enumerate(phase_runs(lmpc_only(z))):
        line(vis, f"paths/quad_{'lmpc' if alone else 'nmpc'}_{n}", quad_up[a: b + 1],
             LMPC_COLOUR if alone else NMPC_COLOUR, 3)
    line(vis, "paths/rover", rover_up, ROVER_PATH_COLOUR, 3)
    line(vis, "paths/dock_point", dock_up, DOCK_COLOUR, 1)
    allp = np.vstack([quad_up, rover_up, dock_up])
    k0 = approach_start(t, quad_up, rover_up, ts)
    view = np.vstack([quad_up[k0:], rover_up[k0:], dock_up[k0:]])  # what the camera frames
    size = float(max(np.max(view.max(axis=0) - view.min(axis=0)), 1.0))
    r_mark = 0.02 * size + 0.03
    sphere(vis, "dock_marker", dock_up[0], 0.5 * r_mark, DOCK_COLOUR, on_top=True)
    beacons = size > BEACON_SCENE_M  # bodies would be a few pixels: mark them too
    if beacons:
        sphere(vis, "beacons/quad", quad_up[0], 0.8 * r_mark, QUAD_COLOUR, on_top=True)
        sphere(vis, "beacons/rover", rover_up[0], 0.8 * r_mark, ROVER_COLOUR, on_top=True)
    if ts is not None:
        sphere(vis, "switch", quad_up[min(k_sw, len(t) - 1)], 0.6 * r_mark, SWITCH_COLOUR)
    L = 0.03 * size + 0.08
    for n, k in enumerate(np.linspace(0, len(t) - 1, HEADING_ARROWS).astype(int)):
        arrow(vis, f"headings/{n}", HEADING_COLOUR, radius=0.04 * L)  # Fig. 21: heading u1
        T = pose_up(xq[k, :3], rot_zyx(xq[k, 6:9]))
        T[:3, :3] = T[:3, :3] @ Y_TO_X @ np.diag([1.0, L, 1.0])  # arrow +y -> body x
        vis[f"headings/{n}"].set_transform(T)
    idx, fps = frame_indices(t, FPS)
    anim = ma.Animation(default_framerate=fps)
    for i, k in enumerate(idx):
        with anim.at_frame(vis, i) as frame:
            frame["quad"].set_transform(pose_up(xq[k, :3], rot_zyx(xq[k, 6:9])))
            frame["rover"].set_transform(
                pose_up(np.array([xr[k, 0], xr[k, 1], 0.0]), rot_zyx(np.array([0, 0, xr[k, 2]]))))
            T = np.eye(4)
            T[:3, 3] = dock_up[k]
            frame["dock_marker"].set_transform(T)
            if beacons:
                T = np.eye(4)
                T[:3, 3] = quad_up[k]
                frame["beacons/quad"].set_transform(T)
                T = np.eye(4)
                T[:3, 3] = rover_up[k]
                frame["beacons/rover"].set_transform(T)
    frame_scene(vis, view.min(axis=0) - 0.3, view.max(axis=0) + 0.3)
    vis.set_animation(anim, play=True, repetitions=LOOP_REPETITIONS)
    scene.legend = [("quadcopter", QUAD_COLOUR), ("rover", ROVER_COLOUR),
                    ("quadcopter path, NMPC + LMPC", NMPC_COLOUR),
                    ("quadcopter path, LMPC only", LMPC_COLOUR),
                    ("rover path", ROVER_PATH_COLOUR), ("docking point", DOCK_COLOUR),
                    ("quadcopter heading u1 (arrows, as Fig. 21)", HEADING_COLOUR)]
    if beacons:
        scene.notes.append("scene > 5 m: bodies also marked by spheres (drawn on top)")
    if ts is not None:
        scene.legend.append((f"NMPC -> LMPC switch at t = {ts:.2f} s", SWITCH_COLOUR))
    else:
        scene.notes.append("no NMPC -> LMPC switch (LMPC throughout)")
    if k0 > 0:
        span = float(np.max(allp.max(axis=0) - allp.min(axis=0)))
        scene.notes.append(f"camera: the final approach from t = {float(t[k0]):.1f} s "
                           f"(the whole path spans {span:.0f} m: scroll to zoom out)")
    scene.notes.append(f"duration {float(t[-1] - t[0]):.1f} s")
    return scene


APPROACH_VIEW_M = 6.0  # the camera frames at most the last this-many metres of the approach


def approach_start(t: np.ndarray, quad_up: np.ndarray, rover_up: np.ndarray,
                   ts: float | None) -> int:
    """First sample the camera frames: all of a short run, else the final approach (from the
    switch, or from where the quadcopter is within APPROACH_VIEW_M of the rover)."""
    span = float(np.max(np.ptp(np.vstack([quad_up, rover_up]), axis=0)))
    if span <= APPROACH_VIEW_M:
        return 0
    gap = np.linalg.norm(quad_up - rover_up, axis=1)
    near = np.flatnonzero(gap > APPROACH_VIEW_M)
    k = int(near[-1]) + 1 if near.size else 0
    if ts is not None:
        k = max(k, int(np.searchsorted(t, ts)))
    return min(k, len(t) - 1)


def export_dock_html(npz_path: str | Path, html_path: str | Path) -> Path:
    """Write the docking replay of ``npz_path`` to ``html_path`` (one self-contained page)."""
    z = load_dock(npz_path)
    return build_dock_scene(z, title=dock_title(z, npz_path)).save_html(html_path)


def dock_title(z: dict, npz_path: str | Path) -> str:
    """Page title: the scenario's name when the result records it."""
    import json

    try:
        scen = json.loads(str(z["summary_json"])).get("scenario", {})
        name = scen.get("name") if isinstance(scen, dict) else str(scen)
    except (KeyError, ValueError, AttributeError):
        name = None
    what = f"{name} scenario" if name else Path(npz_path).name
    return f"UAV-UGV docking, {what}: 3D replay"
