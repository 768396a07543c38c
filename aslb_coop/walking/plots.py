"""PNG plots of a walk plan after the paper's Figures 10-15 (matplotlib, Agg backend).

fig10/fig12: contact and swing foot trajectories of steps 1 and 2 [F_B, x-z plane, equal
aspect]; fig11/fig13: the contact leg's force, nominal vs optimised; fig14: u_B with u_B,ref
and the feet's x; fig15: r_B in F_I with the left and right footholds.  The plan-vs-simulation
figure is :mod:`aslb_coop.walking.plan_vs_sim`.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from aslb_coop.walking.results import WalkResult

LEG_NAME = {2: "right foot (agent 1)", 3: "left foot (agent 2)"}
LEG_COLOUR = {2: "C3", 3: "C0"}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _ends(ax, x, y, colour: str, what: str) -> None:
    """Start (triangle) and end (square) markers of a path."""
    ax.plot(x[0], y[0], "^", color=colour, ms=8, label=f"{what} start")
    ax.plot(x[-1], y[-1], "s", color=colour, ms=7, label=f"{what} end")


def u_ref(res: WalkResult) -> np.ndarray:
    """u_B,ref [m/s, F_B] of the plan's configuration (zeros if absent)."""
    try:
        return np.asarray(json.loads(str(res.config_json))["u_ref"], float)
    except (ValueError, KeyError, TypeError):
        return np.zeros(3)


def write_plots(res: WalkResult, out: str | Path) -> list[Path]:
    """Write fig10..fig15 PNGs into ``out``; returns the paths."""
    plt = _plt()
    out = Path(out)
    paths = []
    figs = (("fig10_step1_trajectories", "fig11_step1_force", "Fig. 10", "Fig. 11"),
            ("fig12_step2_trajectories", "fig13_step2_force", "Fig. 12", "Fig. 13"))
    for s, (fa, fb, la, lb) in enumerate(figs):
        if s >= len(res.step_Nn):
            break
        sel = res.step_index == s
        leg = int(res.contact_leg[sel][0]) if sel.any() else 2
        swing = 5 - leg
        fig, ax = plt.subplots(figsize=(7.5, 4.5))
        pc, ps = res.plan_contact[s], res.plan_swing[s]
        ax.plot(pc[:, 0], pc[:, 2], "o-", ms=3, color=LEG_COLOUR[leg],
                label=f"contact trajectory r_c, {LEG_NAME[leg]}")
        _ends(ax, pc[:, 0], pc[:, 2], LEG_COLOUR[leg], "contact")
        ax.plot(ps[:, 0], ps[:, 2], "x--", ms=3, color=LEG_COLOUR[swing],
                label=f"swing trajectory, {LEG_NAME[swing]}")
        _ends(ax, ps[:, 0], ps[:, 2], LEG_COLOUR[swing], "swing")
        ax.plot([0], [0], "ko", label="CoM (origin)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (forward) [m]")
        ax.set_ylabel("z (right) [m]")
        ax.set_title(f"Step {s + 1}: foot trajectories, N_n = {res.step_Nn[s]} "
                     f"(paper {la}; F_B, x-z)", fontsize=9)
        ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.02, 0.5))
        ax.grid(alpha=0.3)
        paths.append(_save(fig, out / f"{fa}.png", plt))
        t = res.t[sel]
        fig, axs = plt.subplots(3, 1, figsize=(5.5, 6), sharex=True)
        names = ("x (forward)", "y (up)", "z (right)")
        for i, name in enumerate(names):
            axs[i].plot(t, res.contact_force_nominal[sel, i], "-x",
                        label="nominal (from the planned trajectories)")
            axs[i].plot(t, res.contact_force[sel, i], "-o", ms=3,
                        label="optimised (cooperative force QP)")
            axs[i].set_ylabel(f"F_{name[0]} [N]")
            axs[i].grid(alpha=0.3)
        axs[0].legend(fontsize=7)
        axs[-1].set_xlabel("time t [s]")
        fig.suptitle(f"Step {s + 1}: contact force, {LEG_NAME[leg]}, in F_B (paper {lb})",
                     fontsize=10)
        paths.append(_save(fig, out / f"{fb}.png", plt))
    ref = u_ref(res)
    fig, axs = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    axs[0].plot(res.t, res.body_velocity[:, 0], "C0", label="u_B,x (forward)")
    axs[0].plot(res.t, res.body_velocity[:, 2], "C1", label="u_B,z (right)")
    axs[0].axhline(ref[0], color="C0", ls="--", lw=1, label=f"u_B,ref,x = {ref[0]:g} m/s")
    axs[0].axhline(ref[2], color="C1", ls="--", lw=1, label=f"u_B,ref,z = {ref[2]:g} m/s")
    axs[0].set_ylabel("u_B [m/s] (F_B)")
    axs[0].legend(fontsize=7, ncol=2)
    axs[1].plot(res.t, res.foot_right[:, 0], color=LEG_COLOUR[2], label="r_2,x right foot")
    axs[1].plot(res.t, res.foot_left[:, 0], color=LEG_COLOUR[3], label="r_3,x left foot")
    axs[1].set_ylabel("foot x from the CoM [m] (F_B)")
    axs[1].set_xlabel("time t [s]")
    axs[1].legend(fontsize=7)
    for a in axs:
        a.grid(alpha=0.3)
    fig.suptitle("Body velocity u_B and leg motion (paper Fig. 14)", fontsize=10)
    paths.append(_save(fig, out / "fig14_body_velocity.png", plt))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    r = res.body_position
    ax.plot(r[:, 0], r[:, 2], "k", label="body r_B")
    _ends(ax, r[:, 0], r[:, 2], "k", "body")
    holds = np.asarray(res.footholds).reshape(-1, 3)
    for leg in (2, 3):
        k = [s for s in range(len(holds)) if (res.step_index == s).any()
             and int(res.contact_leg[res.step_index == s][0]) == leg]
        if k:
            ax.plot(holds[k, 0], holds[k, 2], "D" if leg == 2 else "o", color=LEG_COLOUR[leg],
                    ls="none", label=f"footholds, {LEG_NAME[leg]}")
    ax.axhline(0.0, color="0.5", lw=0.5)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (forward) [m] (F_I)")
    ax.set_ylabel("z (right) [m] (F_I)")
    ax.set_title("Body position r_B and footholds in F_I (paper Fig. 15)", fontsize=10)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / "fig15_body_position.png", plt))
    return paths


def _save(fig, path: Path, plt) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
