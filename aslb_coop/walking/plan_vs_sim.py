"""Plan vs simulation of a walk: u_B, attitude, foot slip, normal forces and torques over time.

:func:`plan_vs_sim_figure` takes plain arrays (:class:`Track`), so any controller's roll-out can
be drawn against the plan; :func:`tracks_from_walk` reads them from a walk.npz (its ``sim_*``
arrays, written by ``aslb-coop walk --simulate``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

LEGS = ("right", "left")
LEG_COLOUR = {"right": "C3", "left": "C0"}


@dataclass
class Track:
    """One trajectory over time: the plan or a simulation.

    ``t`` [s] (n,); ``body_velocity`` u_B [m/s, F_B] (n, 3); ``base_pose`` [x y z qx qy qz qw]
    (n, 7, world z up) or None; ``normal_force`` per leg [N] (n, 2: right, left) or None;
    ``foot_slip`` per leg [m] (n, 2, NaN out of stance) or None; ``torques`` [N m] (n, 6,
    active joints in plan order) or None; ``fall_time`` [s] or None.
    """

    label: str
    t: np.ndarray
    body_velocity: np.ndarray
    base_pose: np.ndarray | None = None
    normal_force: np.ndarray | None = None
    foot_slip: np.ndarray | None = None
    torques: np.ndarray | None = None
    fall_time: float | None = None


def rpy_deg(base_pose: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw [deg] (n, 3) of the base quaternions (x, y, z, w) in ``base_pose``."""
    import pinocchio as pin

    out = np.zeros((len(base_pose), 3))
    for i, p in enumerate(np.asarray(base_pose, float)):
        R = pin.Quaternion(p[6], p[3], p[4], p[5]).normalized().toRotationMatrix()
        out[i] = np.degrees(pin.rpy.matrixToRpy(R))
    return out


def tracks_from_walk(z: Any, fall_time: float | None = None) -> tuple[Track, Track | None]:
    """(plan, simulation or None) from the arrays of a walk.npz (mapping of arrays)."""
    legs = np.asarray(z["contact_leg"])
    F = np.asarray(z["contact_force"], float)
    normal = np.column_stack([np.where(legs == 2, F[:, 1], 0.0), np.where(legs == 3, F[:, 1],
                                                                          0.0)])
    plan = Track("plan", np.asarray(z["t"], float), np.asarray(z["body_velocity"], float),
                 np.asarray(z["base_pose"], float), normal, None,
                 np.asarray(z["torques"], float))
    if "sim_t" not in z or len(z["sim_t"]) == 0:
        return plan, None
    forces = np.asarray(z["sim_contact_forces"], float)
    sim = Track("simulation", np.asarray(z["sim_t"], float),
                np.asarray(z["sim_body_velocity"], float),
                np.asarray(z["sim_base_pose"], float), forces[:, :, 1],
                np.asarray(z["sim_foot_slip"], float) if "sim_foot_slip" in z else None,
                np.asarray(z["sim_torques"], float) if "sim_torques" in z else None,
                fall_time)
    return plan, sim


def plan_vs_sim_figure(plan: Track, runs: list[Track], path: str | Path,
                       u_ref: np.ndarray | None = None, title: str = "") -> Path:
    """Write the figure (5 panels sharing t) to ``path``; panels without data say so."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(5, 1, figsize=(8.5, 12), sharex=True)
    styles = ["-", "--", "-.", ":"]
    ax[0].step(plan.t, plan.body_velocity[:, 0], where="post", color="k", label="plan u_B,x")
    ax[0].step(plan.t, plan.body_velocity[:, 2], where="post", color="0.55",
               label="plan u_B,z")
    if u_ref is not None:
        ax[0].axhline(u_ref[0], color="g", ls=":", lw=1.2, label=f"u_B,ref,x = {u_ref[0]:g}")
    for k, r in enumerate(runs):
        ls = styles[k % len(styles)]
        ax[0].plot(r.t, r.body_velocity[:, 0], "C1", ls=ls, label=f"{r.label} u_B,x")
        ax[0].plot(r.t, r.body_velocity[:, 2], "C4", ls=ls, label=f"{r.label} u_B,z")
    ax[0].set_ylabel("u_B [m/s] (F_B)")
    for tr, ls, alpha in [(plan, "-", 0.5)] + [(r, styles[k % 4], 1.0)
                                              for k, r in enumerate(runs)]:
        if tr.base_pose is None:
            continue
        a = rpy_deg(tr.base_pose)
        for j, name in enumerate(("roll", "pitch", "yaw")):
            ax[1].plot(tr.t, a[:, j] - a[0, j], color=f"C{j}", ls=ls, alpha=alpha,
                       label=f"{tr.label} {name}")
    ax[1].set_ylabel("attitude change [deg]")
    has_slip = False
    for k, r in enumerate(runs):
        if r.foot_slip is None:
            continue
        has_slip = True
        for i, leg in enumerate(LEGS):
            ax[2].plot(r.t, 1000 * r.foot_slip[:, i], color=LEG_COLOUR[leg],
                       ls=styles[k % 4], label=f"{r.label}, {leg} foot")
    if not has_slip:
        ax[2].text(0.5, 0.5, "no slip recorded for these runs", ha="center",
                   transform=ax[2].transAxes)
    ax[2].set_ylabel("foot slip in stance [mm]")
    for tr, ls in [(plan, "-")] + [(r, styles[(k + 1) % 4]) for k, r in enumerate(runs)]:
        if tr.normal_force is None:
            continue
        for i, leg in enumerate(LEGS):
            ax[3].plot(tr.t, tr.normal_force[:, i], color=LEG_COLOUR[leg], ls=ls,
                       alpha=0.6 if tr is plan else 1.0, label=f"{tr.label}, {leg} foot")
    ax[3].set_ylabel("normal force F_y [N]")
    for tr, ls in [(plan, "-")] + [(r, styles[(k + 1) % 4]) for k, r in enumerate(runs)]:
        if tr.torques is None:
            continue
        for j in range(tr.torques.shape[1]):
            ax[4].plot(tr.t, tr.torques[:, j], color=f"C{j}", ls=ls, lw=0.9,
                       label=f"{tr.label} τ_{j}" if tr is plan or j == 0 else None)
    ax[4].set_ylabel("active joint torque τ [N m]")
    ax[4].set_xlabel("time t [s]")
    for r in runs:
        if r.fall_time is not None:
            for a in ax:
                a.axvline(r.fall_time, color="r", lw=1.0,
                          label=f"{r.label}: fall" if a is ax[0] else None)
    for a in ax:
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=6, ncol=4, loc="upper left")
    fig.suptitle(title or "Walk: plan vs forward-dynamics simulation", fontsize=11)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
