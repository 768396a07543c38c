"""The meshcat page of a balance run (``aslb-coop balance ROBOT --html F``).

The robot with its URDF meshes, each agent of its split in its colour, the contact force of
every contact as an arrow from its measured centre of pressure (a point foot: its contact
point), the CoM and its ground projection, the support polygon (the convex hull of the soles'
corners or of the feet at the start) and the metrics as notes.
"""

from __future__ import annotations

import numpy as np

FORCE_COLOUR = 0x9467BD
COM_COLOUR = 0x111111
SUPPORT_COLOUR = 0x17BECF
FPS = 30
ROBOT_ALPHA = 0.45  # the meshes' opacity: the force arrows inside the legs show
WEIGHT_ARROW = 0.6  # a force arrow equal to the robot's weight is this many robot sizes


def support_polygon(points: np.ndarray) -> np.ndarray:
    """Closed loop (m + 1, 3) of the convex hull of ground points (n, 3) [m] in x, y."""
    pts = np.asarray(points, dtype=float)
    if pts.shape[0] < 3:
        return np.vstack([pts, pts[:1]])
    from scipy.spatial import ConvexHull, QhullError

    try:
        idx = list(ConvexHull(pts[:, :2]).vertices)
    except QhullError:      # collinear feet: the segment between the extremes
        idx = [int(np.argmin(pts[:, 0] + pts[:, 1])), int(np.argmax(pts[:, 0] + pts[:, 1]))]
    return pts[idx + idx[:1]]


def build_balance_scene(res, robot, title: str | None = None, scene=None):
    """A :class:`~coop_common.meshcat.scene.Scene` replaying a
    :class:`~aslb_coop.control.balance_metrics.BalanceResult` of a
    :class:`~aslb_coop.control.balance_robot.BalanceRobot`."""
    import meshcat.animation as ma

    from aslb_coop.robots.loading import load_robot
    from aslb_coop.views.agents_view import joint_owner
    from coop_common.meshcat.markers import arrow, line, record_arrow, sphere, translation
    from coop_common.meshcat.npz_input import frame_indices
    from coop_common.meshcat.robot_layer import (
        RobotLayer,
        agent_colour,
        rgba,
        robot_scale,
        visual_geometry,
    )
    from coop_common.meshcat.scene import LOOP_REPETITIONS, Scene, frame_scene

    a = res.arrays
    loaded = load_robot(robot.profile.robot, fixed_base=False)
    model = loaded.model
    split = robot.robot.split
    owner = joint_owner(model, split)
    scene = Scene.offline(title=title or f"{res.robot} balancing ({res.engine})") \
        if scene is None else scene
    vis = scene.vis
    geom, source = visual_geometry(model, loaded.path)
    cols = [rgba(agent_colour(int(owner[o.parentJoint])), ROBOT_ALPHA)   # the forces show
            for o in geom.geometryObjects]
    layer = RobotLayer(vis, model, geom, "robot", cols)
    t, Q, com = a["t"], a["q"], a["com"]
    F, P = a["force"], a["cop"]
    size = robot_scale(model)
    scale = WEIGHT_ARROW * size / (robot.mass * 9.81)       # [m/N]
    names = [c.name for c in robot.profile.contacts]
    for name in names:
        arrow(vis, f"force/{name}", FORCE_COLOUR, radius=0.015 * size)
    sphere(vis, "com", com[0], 0.03 * size, COM_COLOUR, on_top=True)
    sphere(vis, "com_ground", com[0] * [1, 1, 0], 0.015 * size, COM_COLOUR)
    line(vis, "support", support_polygon(a["support"]) + [0.0, 0.0, 1e-3], SUPPORT_COLOUR,
         width=3.0)
    idx, fps = frame_indices(t, FPS)
    anim = ma.Animation(default_framerate=fps)
    for i, k in enumerate(idx):
        with anim.at_frame(vis, i) as frame:
            layer.record(frame, Q[k])
            frame["com"].set_transform(translation(com[k]))
            frame["com_ground"].set_transform(translation(com[k] * [1, 1, 0]))
            for j, name in enumerate(names):
                on = np.all(np.isfinite(P[k, j])) and F[k, j, 2] > 0
                record_arrow(frame, f"force/{name}", P[k, j] if on else com[k] * [1, 1, 0],
                             scale * F[k, j] if on else np.zeros(3))
    pts = np.vstack([Q[:, :3], a["support"], com])
    frame_scene(vis, pts.min(axis=0) - 0.3 * size, pts.max(axis=0) + 0.3 * size)
    vis.set_animation(anim, play=True, repetitions=LOOP_REPETITIONS)
    scene.legend = [(f"agent {k}: {ag.name}", agent_colour(k))
                    for k, ag in enumerate(split.agents)]
    scene.legend += [("contact forces (engine), from the CoP", FORCE_COLOUR),
                     ("CoM and its ground projection", COM_COLOUR),
                     ("support polygon (start)", SUPPORT_COLOUR)]
    status = (f"fell at t = {res.fall_time:.2f} s: {res.fall_reason}" if res.fell
              else f"stood {res.duration_s:.2f} s")
    scene.notes += [f"{res.robot} ({res.engine}): {status}",
                    f"CoM error rms {1e3 * res.com_error_rms_m:.2f} mm, max "
                    f"{1e3 * res.com_error_max_m:.2f} mm; orientation rms "
                    f"{res.orientation_error_rms_deg:.2f} deg",
                    f"max |tau| {100 * res.max_torque_ratio:.0f} % of its limit; slip "
                    f"{1e3 * res.slip_max_m:.2f} mm; QP failures {res.qp_failures}",
                    f"force arrows: {scale * 1e3:.2g} mm/N",
                    "geometry: " + ("URDF meshes" if source == "urdf" else "primitives")]
    return scene


__all__ = ["build_balance_scene", "support_polygon"]
