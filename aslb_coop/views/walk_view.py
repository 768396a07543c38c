"""Replay an ASLB walk (``walk.npz``, format ``aslb-walk/1``) as a self-contained page.

Shows the robot (urdf/aslb.urdf, each agent of the paper's split in its colour: body, right
leg, left leg), the base trail, the contact force of the stance foot as an arrow and the
planned footholds as discs.  With simulated trajectories (keys ``sim_*``: at least
``sim_q_tree``, optionally ``sim_t``, ``sim_contact_forces`` (K, 2, 3) or ``sim_contact_force``
(K, 3), ``sim_feet``, ``sim_touchdowns``) the simulated robot is the main actor, with the
contact force of each foot in contact and the footholds it really made; the plan is then a
faint ghost in the same world frame, on its own clock.

Conventions: ``q_tree`` is Pinocchio's configuration of urdf/aslb.urdf (free flyer first, z-up
world); ``contact_force`` [N] is expressed in F_B (the URDF base frame: x forward, y up,
z lateral right), so the world force is ``R_WB f`` with ``R_WB`` from the base quaternion of
``q_tree``.  Arrows start at the stance foot frame (``right_foot``/``left_foot``) placed from
``q_tree`` and are drawn at :data:`FORCE_SCALE_M_PER_N` (at most ``MAX_ARROW_M`` long).
``footholds`` are in the paper's inertial frame F_I (F_B at t = 0, aslb_coop.walking.results):
world point = M_WB(0) * p with M_WB(0) the base placement of the first sample, its height set
to the ground (the lower foot's at t = 0).

A closed-loop walk of another robot (format ``robot-walk/1``) is replayed by
:mod:`aslb_coop.views.robot_walk_view`; :func:`~aslb_coop.views.walk_data.load_walk`,
:func:`build_walk_scene` and :func:`export_walk_html` hand it over. Reading and checking the
arrays, and the world quantities drawn from them: :mod:`aslb_coop.views.walk_data`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.errors import InputError
from aslb_coop.views.walk_data import (
           finite_prefix,
           footholds_world,
           is_other_robot,
           load_walk,
           per_foot_forces,
           sim_footholds,
           world_force,
)
from coop_common.meshcat.markers import arrow, disc, line, record_arrow

GHOST_OPACITY = 0.2
MAX_ARROW_M = 0.3
FORCE_SCALE_M_PER_N = 0.01
FPS = 30
FORCE_COLOUR = 0xF032E6  # magenta: far in hue from the agents (red, green, blue)
SIM_FORCE_COLOUR = 0xFF7F0E
FOOTHOLD_COLOUR = 0x222222
SIM_FOOTHOLD_COLOUR = 0xFF7F0E
TRAIL_COLOUR = 0x1F77B4


def _force_scale(f: np.ndarray) -> float:
    fmax = float(np.max(np.linalg.norm(f, axis=1))) if f.size else 0.0
    return min(FORCE_SCALE_M_PER_N, MAX_ARROW_M / fmax) if fmax > 0 else FORCE_SCALE_M_PER_N


def _record_forces(frame, name, layer, feet, q, f2, scale) -> None:
    """One arrow per foot (simulation) or the stance foot's (plan), from the foot frame."""
    if name != "sim":
        j = int(np.argmax(np.linalg.norm(f2, axis=1)))
        if not np.any(f2[j]):
            record_arrow(frame, f"{name}_force", np.zeros(3), np.zeros(3))
            return
        leg = ("right", "left")[j]
        record_arrow(frame, f"{name}_force", layer.data.oMf[feet[leg]].translation,
                     scale * world_force(q, f2[j]))
        return
    for j, leg in enumerate(("right", "left")):
        vec = scale * world_force(q, f2[j]) if np.any(f2[j]) else np.zeros(3)
        record_arrow(frame, f"{name}_force/{leg}", layer.data.oMf[feet[leg]].translation, vec)


def sim_caption(z: dict[str, np.ndarray]) -> str:
    """What the page shows: the simulated robot solid, the plan faint, where, and any fall."""
    ctrl = str(z["sim_control"]) if "sim_control" in z else "open-loop replay"
    eng = f", {z['sim_engine']}" if "sim_engine" in z else ""
    text = (f"solid robot: the simulation ({ctrl}{eng}); faint robot: the plan, in the same "
            "world frame and on its own clock")
    if "sim_fell" in z and bool(z["sim_fell"]):
        text += f"; the simulated robot fell at t = {float(z['sim_fall_time']):.2f} s"
    return text


def build_walk_scene(z: dict[str, np.ndarray], title: str = "ASLB walk", scene=None):
    """A :class:`Scene` replaying the walk arrays ``z`` (see :func:`.walk_data.load_walk`)."""
    if is_other_robot(z):
        from aslb_coop.views.robot_walk_view import build_robot_walk_scene

        return build_robot_walk_scene(z, title=title, scene=scene)
    import meshcat.animation as ma
    import pinocchio as pin

    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_robot
    from aslb_coop.views.agents_view import agent_label, joint_owner
    from coop_common.meshcat.robot_layer import RobotLayer, agent_colour, rgba, visual_geometry
    from coop_common.meshcat.scene import LOOP_REPETITIONS, Scene, frame_scene

    loaded = load_robot("aslb", fixed_base=False)
    model = loaded.model
    if z["q_tree"].shape[1] != model.nq:
        raise InputError(f"walk q_tree has {z['q_tree'].shape[1]} coordinates, "
                         f"urdf/aslb.urdf needs {model.nq}")
    split = split_model(model)
    owner = joint_owner(model, split)
    scene = Scene.offline(title=title) if scene is None else scene
    vis = scene.vis
    # a run: (name, t, Q, per-foot forces (K, 2, 3) in F_B or None, opacity, arrow colour)
    runs: list[tuple[Any, ...]] = [("plan", z["t"], z["q_tree"],
                                    per_foot_forces(z["contact_force"], z["contact_leg"]), 1.0,
                                    FORCE_COLOUR)]
    sim_note, sim_holds = "", np.zeros((0, 3))
    if "sim_q_tree" in z and z["sim_q_tree"].shape[1] == model.nq:
        st = z.get("sim_t", z["t"])
        n = finite_prefix(z)
        if n == 0:
            sim_note = "simulation not finite from its first sample: not shown"
        elif n < st.shape[0]:
            sim_note = f"simulation not finite after t = {float(st[n - 1]):.3f} s: shown to there"
        if st.shape[0] == z["sim_q_tree"].shape[0] and n > 0:
            F2 = z.get("sim_contact_forces")
            if F2 is not None and F2.shape == (st.shape[0], 2, 3):
                F = F2[:n]
            elif "sim_contact_force" in z and z["sim_contact_force"].shape == (st.shape[0], 3):
                legs = z.get("sim_contact_leg", z["contact_leg"])
                F = per_foot_forces(z["sim_contact_force"][:n], legs[:n])
            else:
                F = None
            runs = [("sim", st[:n], z["sim_q_tree"][:n], F, 1.0, SIM_FORCE_COLOUR),
                    ("plan", z["t"], z["q_tree"], None, GHOST_OPACITY, FORCE_COLOUR)]
            sim_holds = sim_footholds(z, n)
    feet = {leg: model.getFrameId(f"{leg}_foot") for leg in ("right", "left")}
    anim = ma.Animation(default_framerate=FPS)
    data0 = model.createData()
    pin.framesForwardKinematics(model, data0, z["q_tree"][0])
    ground = min(data0.oMf[model.getFrameId(f"{leg}_foot")].translation[2]
                 for leg in ("right", "left"))  # the lower foot at t = 0 stands on the ground
    holds = footholds_world(z, ground)
    pts = [holds]
    dur = max(float(r[1][-1] - r[1][0]) for r in runs) if z["t"].size else 0.0
    fps = min(FPS, 3000 / dur) if dur > 0 else FPS
    n_frames = int(np.floor(dur * fps)) + 1
    anim.default_framerate = fps
    for name, t, Q, F, alpha, fcol in runs:
        geom, _ = visual_geometry(model, loaded.path)
        cols = [rgba(agent_colour(int(owner[o.parentJoint])), alpha)
                for o in geom.geometryObjects]
        layer = RobotLayer(vis, model, geom, name, cols)
        line(vis, f"{name}_trail", Q[:, :3], TRAIL_COLOUR)
        pts.append(Q[:, :3])
        has_f = F is not None
        if has_f:
            scale = _force_scale(F.reshape(-1, 3))
            for path in ([f"{name}_force/{leg}" for leg in feet] if name == "sim"
                         else [f"{name}_force"]):
                arrow(vis, path, fcol, radius=0.012)
        # every run gets the same number of frames (the longest run's), holding its last
        # sample: meshcat loops each clip on its own, so equal lengths keep them in step
        idx = np.clip(np.searchsorted(t, t[0] + np.arange(n_frames) / fps), 0, len(t) - 1)
        for i, k in enumerate(idx):
            with anim.at_frame(vis, i) as frame:
                layer.record(frame, Q[k])
                if has_f:
                    _record_forces(frame, name, layer, feet, Q[k], F[k], scale)
    for s, p in enumerate(holds):
        disc(vis, f"footholds/{s}", p, 0.03, FOOTHOLD_COLOUR)
    for s, p in enumerate(sim_holds):
        disc(vis, f"sim_footholds/{s}", p, 0.02, SIM_FOOTHOLD_COLOUR)
    if sim_holds.size:
        pts.append(sim_holds)
    allp = np.vstack(pts)
    frame_scene(vis, allp.min(axis=0) - 0.2, allp.max(axis=0) + 0.2)
    vis.set_animation(anim, play=True, repetitions=LOOP_REPETITIONS)
    scene.legend = sorted((agent_label(model, a, k), agent_colour(k))
                          for k, a in enumerate(split.agents))
    if runs[0][0] == "sim":
        scene.legend += [("contact forces (simulation)", SIM_FORCE_COLOUR),
                         ("base trails", TRAIL_COLOUR), ("planned footholds", FOOTHOLD_COLOUR)]
        if sim_holds.size:
            scene.legend.append(("simulated footholds (touchdowns)", SIM_FOOTHOLD_COLOUR))
        scene.notes.append(sim_caption(z))
    else:
        scene.legend += [("contact force (plan)", FORCE_COLOUR), ("base trail", TRAIL_COLOUR),
                         ("planned footholds", FOOTHOLD_COLOUR)]
    if sim_note:
        scene.notes.append(sim_note)
    scene.notes.append(f"{len(z['footholds'])} footholds, {dur:.2f} s")
    return scene


def export_walk_html(npz_path: str | Path, html_path: str | Path) -> Path:
    """Write the walk replay of ``npz_path`` to ``html_path`` (one self-contained page)."""
    z = load_walk(npz_path)
    return build_walk_scene(z, title=walk_title(z, npz_path)).save_html(html_path)


def walk_title(z: Any, npz_path: str | Path) -> str:
    """Page title: plan alone, or plan and simulation (another robot: its closed loop)."""
    if is_other_robot(z):
        from aslb_coop.views.robot_walk_view import robot_walk_title

        return robot_walk_title(z, npz_path)
    what = "plan and simulation" if "sim_q_tree" in z else "plan"
    return f"ASLB walk ({what}): 3D replay of {Path(npz_path).name}"


__all__ = ["build_walk_scene", "export_walk_html", "sim_caption", "walk_title"]
