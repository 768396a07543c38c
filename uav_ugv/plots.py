"""PNG figures of a docking run, after the paper's Figures 19-25 (matplotlib, Agg backend).

states.png (Fig. 19/22), inputs.png (Fig. 20/23), trajectory.png (Fig. 21: path with heading
u1 arrows), position_error.png (Fig. 24), nmpc_time.png (Fig. 25, NMPC time per trigger).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _switch(ax, d):
    st = float(d["switch_time"])
    if np.isfinite(st):
        ax.axvline(st, color="k", ls=":", lw=0.8)


def plot_all(d: dict, out: str | Path) -> list[Path]:
    """Write the five PNGs of the npz dict ``d`` (``results.read_npz``) into ``out``."""
    plt = _plt()
    out = Path(out)
    t, xq, uq = d["t"], d["quad_state"], d["quad_input"]
    files = []

    fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    names = [("p [m]", "xyz"), ("v [m/s]", "xyz"), ("e [rad]", ("roll", "pitch", "yaw")),
             ("w [rad/s]", "xyz")]
    for i, (lab, comp) in enumerate(names):
        for j in range(3):
            axs[i].plot(t, xq[:, 3 * i + j], label=comp[j])
        axs[i].set_ylabel(lab)
        axs[i].legend(loc="upper right", fontsize=7)
        axs[i].grid(alpha=0.3)
        _switch(axs[i], d)
    axs[-1].set_xlabel("t [s]")
    fig.suptitle("Quadcopter states (NED, z down)")
    files.append(_save(fig, out / "states.png", plt))

    fig, axs = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    axs[0].plot(t, uq[:, 0])
    axs[0].axhline(12.0, color="r", ls="--", lw=0.8)
    axs[0].set_ylabel("f [N]")
    for j, c in enumerate("xyz"):
        axs[1].plot(t, uq[:, 1 + j], label=f"t_{c}")
    axs[1].set_ylabel("t [N m]")
    axs[1].legend(fontsize=7)
    axs[1].set_xlabel("t [s]")
    for a in axs:
        a.grid(alpha=0.3)
        _switch(a, d)
    files.append(_save(fig, out / "inputs.png", plt))

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    xr = d["rover_state"]
    ax.plot(xq[:, 0], xq[:, 1], -xq[:, 2], label="quad")
    ax.plot(xr[:, 0], xr[:, 1], np.zeros(len(xr)), label="rover")
    step = max(1, len(t) // 25)
    yaw = xq[::step, 8]
    ax.quiver(xq[::step, 0], xq[::step, 1], -xq[::step, 2], np.cos(yaw), np.sin(yaw),
              np.zeros_like(yaw), length=0.08 * float(np.ptp(xq[:, :2]) + 1.0), color="C3",
              label="heading u1")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("height [m]")
    ax.legend(fontsize=7)
    files.append(_save(fig, out / "trajectory.png", plt))

    fig, ax = plt.subplots(figsize=(8, 4))
    err = d["quad_state"][:, :3] - d["dock_point"]
    for j, c in enumerate("xyz"):
        ax.plot(t, err[:, j], label=f"e_{c}")
    ax.set_ylabel("quad - dock point [m]")
    ax.set_xlabel("t [s]")
    ax.legend()
    ax.grid(alpha=0.3)
    _switch(ax, d)
    files.append(_save(fig, out / "position_error.png", plt))

    fig, ax = plt.subplots(figsize=(8, 4))
    if d["nmpc_solve_ms"].size:
        ax.stem(d["nmpc_trigger_t"], d["nmpc_solve_ms"], markerfmt=".", basefmt=" ")
    else:
        ax.text(0.5, 0.5, "NMPC never triggered (LMPC only)", ha="center",
                transform=ax.transAxes)
    ax.set_ylabel("NMPC solve [ms]")
    ax.set_xlabel("trigger time [s]")
    ax.grid(alpha=0.3)
    files.append(_save(fig, out / "nmpc_time.png", plt))
    return files


def _save(fig, path: Path, plt) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
