"""PNG plots of a robot's closed-loop walk (the arrays of a ``robot-walk/1`` walk.npz).

``walk_path.png``: top view of the CoM path and the footholds (made, and the controller's
targets) [m]; ``walk_tracking.png``: the step-average heading-frame velocity (forward, left)
[m/s] against the command, the base yaw [rad] against the commanded heading, and every
joint's |tau| [N m] against its limit. matplotlib, Agg backend.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

LEG_COLOUR = ("C3", "C0")  # right, left


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def base_yaw(Q: np.ndarray) -> np.ndarray:
    """Unwrapped yaw [rad] of the base's x axis, from the free-flyer quaternions of ``Q``."""
    x, y, z, w = Q[:, 3], Q[:, 4], Q[:, 5], Q[:, 6]
    return np.unwrap(np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


def step_velocities(z: dict) -> tuple[np.ndarray, np.ndarray]:
    """(t_mid [s], v (S, 2) [m/s]): the CoM displacement between consecutive touchdowns in
    the heading frame (forward, left) of the base yaw at the first, over the step time."""
    t, com, td = z["sim_t"], z["sim_com"], np.asarray(z["sim_touchdowns"], int)
    yaw = base_yaw(z["sim_q_tree"])
    mids, vs = [], []
    for i, j in zip(td[:-1], td[1:], strict=False):
        d = com[j, :2] - com[i, :2]
        c, s = np.cos(yaw[i]), np.sin(yaw[i])
        vs.append(np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]]) / (t[j] - t[i]))
        mids.append(0.5 * (t[i] + t[j]))
    return np.asarray(mids), np.asarray(vs).reshape(-1, 2)


def path_figure(z: dict, path: Path) -> Path:
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 5))
    com = z["sim_com"]
    ax.plot(com[:, 0], com[:, 1], "k-", lw=1.2, label="CoM")
    feet, contact = z["sim_feet"], z["sim_contact"]
    for j, leg in enumerate(("right", "left")):
        on = np.flatnonzero(contact[1:, j] & ~contact[:-1, j]) + 1
        ax.plot(feet[on, j, 0], feet[on, j, 1], "o", color=LEG_COLOUR[j], ms=6,
                label=f"{leg} foot touchdowns")
    td = np.asarray(z["sim_touchdowns"], int)
    tgt = z.get("sim_foothold")
    if tgt is not None and td.size:
        aims = tgt[np.clip(td - 1, 0, len(tgt) - 1)]
        ax.plot(aims[:, 0], aims[:, 1], "x", color="0.3", ms=6, label="foothold targets")
    ax.set_xlabel("x [m] (world)")
    ax.set_ylabel("y [m] (world)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    name = str(z.get("robot_name", z.get("robot", "robot")))
    ax.set_title(f"{name}: CoM path and footholds (top view)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def tracking_figure(z: dict, path: Path) -> Path:
    plt = _plt()
    cmd = np.asarray(z.get("sim_command", np.zeros(3)), float)
    t = z["sim_t"]
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    tm, v = step_velocities(z)
    for k, (what, c) in enumerate((("forward", "C0"), ("left", "C1"))):
        axes[0].plot(tm, v[:, k], "o-", color=c, label=f"{what} (per step)")
        axes[0].axhline(cmd[k], color=c, ls="--", lw=1, label=f"{what} command")
    axes[0].set_ylabel("heading-frame\nvelocity [m/s]")
    yaw = base_yaw(z["sim_q_tree"])
    walking = np.flatnonzero(np.asarray(z.get("sim_phase", np.ones_like(t))) != 0)
    k0 = int(walking[0]) if walking.size else 0
    ref = yaw[k0] + cmd[2] * np.maximum(t - t[k0], 0.0)
    axes[1].plot(t, yaw, "k-", lw=1, label="base yaw")
    axes[1].plot(t, ref, "k--", lw=1, label=f"command ({cmd[2]:g} rad/s)")
    axes[1].set_ylabel("yaw [rad]")
    tau = np.abs(np.asarray(z["sim_tau"], float))
    axes[2].plot(t, tau, lw=0.8)
    lim = np.asarray(z.get("sim_torque_limit", []), float)
    if lim.size:
        axes[2].axhline(float(lim.max()), color="r", ls="--", lw=1, label="torque limit")
    axes[2].set_ylabel("|tau| [N m]")
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    name = str(z.get("robot_name", z.get("robot", "robot")))
    axes[0].set_title(f"{name}: closed-loop walk against the command")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_walk_plots(z: dict, out: str | Path) -> list[Path]:
    """Both figures into folder ``out``; returns their paths."""
    out = Path(out)
    return [path_figure(z, out / "walk_path.png"), tracking_figure(z, out / "walk_tracking.png")]


__all__ = ["base_yaw", "step_velocities", "write_walk_plots"]
