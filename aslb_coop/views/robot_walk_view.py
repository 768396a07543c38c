"""Replay the closed-loop walk of any profiled robot (``walk.npz``, format ``robot-walk/1``).

Written by ``aslb-coop walk --robot NAME --simulate`` (:mod:`aslb_coop.cli.walk_biped`). Shows
the robot with its URDF meshes (example-robot-data's STL files; primitives when they do not
resolve), each agent of its split in its colour (body, right leg, left leg: the agents that
carry the feet), the base trail, the contact force of each foot in contact as an arrow from
the foot, the controller's foothold targets and the footholds the simulation really made.

Keys: ``robot`` (a catalog name or URDF path, loaded with a free-flyer root), ``robot_cuts``
(the split's cut joints), ``robot_contacts`` ('NAME=FRAME'), ``sim_t`` [s], ``sim_q_tree``
(the engines' configuration: free flyer first, z-up world), ``sim_force`` (K, 2, 3) [N] world
frame, ``sim_feet`` (K, 2, 3) [m] the contact points (right, left), ``sim_contact`` (K, 2),
``sim_touchdowns`` (sample indices), ``sim_foothold`` (K, 3) [m] the controller's target.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.errors import InputError
from coop_common.meshcat.markers import arrow, disc, line, record_arrow
from coop_common.meshcat.npz_input import check_samples, frame_indices, load_result

ROBOT_WALK_FORMAT = "robot-walk/1"
ROBOT_WALK_KEYS = {"robot": 0, "robot_cuts": 1, "robot_contacts": 1, "sim_t": 1,
                   "sim_q_tree": 2, "sim_force": 3, "sim_feet": 3, "sim_contact": 2,
                   "sim_touchdowns": 1}
LEGS = ("right", "left")
FPS = 30
FORCE_COLOUR = 0xFF7F0E
TARGET_COLOUR = 0x222222
FOOTHOLD_COLOUR = 0xFF7F0E
TRAIL_COLOUR = 0x1F77B4
WEIGHT_ARROW = 0.6  # length of a force arrow equal to the robot's weight [robot sizes]


def is_robot_walk(path: str | Path) -> bool:
    """Whether ``path`` is an .npz whose ``format`` is :data:`ROBOT_WALK_FORMAT`."""
    try:
        with np.load(path, allow_pickle=False) as z:
            return "format" in z.files and str(z["format"]) == ROBOT_WALK_FORMAT
    except (OSError, ValueError, EOFError):
        return False


def load_robot_walk(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of a robot walk; InputError (one line) for anything else."""
    z = load_result(path, ROBOT_WALK_FORMAT, ROBOT_WALK_KEYS)
    check_samples(z, path, "sim_t", ("sim_q_tree", "sim_force", "sim_feet", "sim_contact"))
    if z["sim_force"].shape[1:] != (2, 3) or z["sim_feet"].shape[1:] != (2, 3):
        raise InputError(f"cannot replay '{path}': sim_force and sim_feet must be (K, 2, 3)")
    return z


def contact_frames(z: dict[str, np.ndarray]) -> dict[str, str]:
    """Contact name -> frame, from ``robot_contacts`` ('NAME=FRAME')."""
    return dict(str(s).split("=", 1) for s in z["robot_contacts"].tolist())


def agent_roles(model: Any, split: Any, owner: np.ndarray, feet: dict[str, str]) -> list[str]:
    """Legend label of every agent: the root's 'body', an agent carrying a foot '<foot> leg'."""
    roles = {0: "body"}
    for leg, frame in feet.items():
        if model.existFrame(frame):
            roles.setdefault(int(owner[model.frames[model.getFrameId(frame)].parentJoint]),
                             f"{leg} leg")
    return [f"agent {k}: {a.name}" + (f" ({roles[k]})" if k in roles else "")
            for k, a in enumerate(split.agents)]


def touchdown_footholds(z: dict[str, np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """(made, targets): world positions [m] of the landing foot at each touchdown and the
    controller's foothold target just before it; (0, 3) each when absent."""
    feet, contact = z["sim_feet"], z["sim_contact"]
    target = z.get("sim_foothold")
    made, aims = [], []
    for k in np.asarray(z["sim_touchdowns"], int):
        if not 0 < k < n:
            continue
        new = np.flatnonzero(contact[k] & ~contact[k - 1])
        for j in (new if new.size else np.flatnonzero(contact[k])):
            made.append(feet[k, j])
        if target is not None and np.all(np.isfinite(target[k - 1])):
            aims.append(target[k - 1])
    return np.asarray(made).reshape(-1, 3), np.asarray(aims).reshape(-1, 3)


def build_robot_walk_scene(z: dict[str, np.ndarray], title: str = "walk", scene=None):
    """A :class:`Scene` replaying the robot walk arrays ``z`` (see :func:`load_robot_walk`)."""
    import meshcat.animation as ma
    import pinocchio as pin

    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_robot
    from aslb_coop.views.agents_view import joint_owner
    from coop_common.meshcat.robot_layer import (
        RobotLayer,
        agent_colour,
        rgba,
        robot_scale,
        visual_geometry,
    )
    from coop_common.meshcat.scene import LOOP_REPETITIONS, Scene, frame_scene

    loaded = load_robot(str(z["robot"]), fixed_base=False)
    model = loaded.model
    Q = z["sim_q_tree"]
    if Q.shape[1] != model.nq:
        raise InputError(f"walk sim_q_tree has {Q.shape[1]} coordinates, robot "
                         f"'{z['robot']}' needs {model.nq}")
    cuts = [str(c) for c in z["robot_cuts"].tolist()]
    split = split_model(model, cuts or None)
    owner = joint_owner(model, split)
    scene = Scene.offline(title=title) if scene is None else scene
    vis = scene.vis
    geom, source = visual_geometry(model, loaded.path)
    cols = [rgba(agent_colour(int(owner[o.parentJoint]))) for o in geom.geometryObjects]
    layer = RobotLayer(vis, model, geom, "robot", cols)
    t, F, P = z["sim_t"], z["sim_force"], z["sim_feet"]
    n = t.shape[0]
    line(vis, "trail", Q[:, :3], TRAIL_COLOUR)
    size = robot_scale(model)
    weight = float(pin.computeTotalMass(model)) * 9.81
    scale = WEIGHT_ARROW * size / weight  # [m/N]: the robot's weight is WEIGHT_ARROW sizes
    for leg in LEGS:
        arrow(vis, f"force/{leg}", FORCE_COLOUR, radius=0.02 * size)
    idx, fps = frame_indices(t, FPS)
    anim = ma.Animation(default_framerate=fps)
    for i, k in enumerate(idx):
        with anim.at_frame(vis, i) as frame:
            layer.record(frame, Q[k])
            for j, leg in enumerate(LEGS):
                on = bool(z["sim_contact"][k, j]) and np.any(F[k, j])
                record_arrow(frame, f"force/{leg}", P[k, j],
                             scale * F[k, j] if on else np.zeros(3))
    made, aims = touchdown_footholds(z, n)
    r = 0.06 * size
    for s, p in enumerate(aims):
        disc(vis, f"targets/{s}", p, r, TARGET_COLOUR)
    for s, p in enumerate(made):
        disc(vis, f"footholds/{s}", p + np.array([0.0, 0.0, 0.002]), 0.6 * r, FOOTHOLD_COLOUR)
    pts = np.vstack([Q[:, :3], P.reshape(-1, 3), made, aims])
    frame_scene(vis, pts.min(axis=0) - 0.2 * size, pts.max(axis=0) + 0.2 * size)
    vis.set_animation(anim, play=True, repetitions=LOOP_REPETITIONS)
    labels = agent_roles(model, split, owner, contact_frames(z))
    scene.legend = [(lab, agent_colour(k)) for k, lab in enumerate(labels)]
    scene.legend += [("contact forces (simulation)", FORCE_COLOUR), ("base trail", TRAIL_COLOUR),
                     ("foothold targets (controller)", TARGET_COLOUR),
                     ("footholds made (touchdowns)", FOOTHOLD_COLOUR)]
    eng = f", {z['sim_engine']}" if "sim_engine" in z else ""
    scene.notes.append(f"{z.get('robot_name', z['robot'])}: closed-loop walk (wbc{eng}), "
                       f"{len(made)} touchdowns, {float(t[-1] - t[0]):.2f} s")
    if "sim_fell" in z and bool(z["sim_fell"]):
        scene.notes.append(f"the robot fell at t = {float(z['sim_fall_time']):.2f} s")
    scene.notes.append(f"force arrows: {scale * 1e3:.2g} mm/N (the weight, {weight:.3g} N, "
                       f"is {WEIGHT_ARROW * size:.2g} m)")
    scene.notes.append("geometry: " + ("URDF meshes" if source == "urdf" else
                                       "primitives from the model"))
    return scene


def robot_walk_title(z: Any, npz_path: str | Path) -> str:
    name = str(z["robot_name"]) if "robot_name" in z else str(z["robot"])
    return f"{name} walk (closed loop): 3D replay of {Path(npz_path).name}"


def export_robot_walk_html(npz_path: str | Path, html_path: str | Path) -> Path:
    """Write the replay of the robot walk ``npz_path`` to ``html_path`` (one page)."""
    z = load_robot_walk(npz_path)
    return build_robot_walk_scene(z, title=robot_walk_title(z, npz_path)).save_html(html_path)


__all__ = ["ROBOT_WALK_FORMAT", "build_robot_walk_scene", "export_robot_walk_html",
           "is_robot_walk", "load_robot_walk", "robot_walk_title"]
