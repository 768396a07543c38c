"""PNG figures of a docking run, after the paper's Figures 19-25 (matplotlib, Agg backend).

states.png (Fig. 19 proximity / Fig. 22 long range), inputs.png (Fig. 20 / 23),
trajectory.png (Fig. 21: 3D path, true aspect, heading u1), position_error.png (Fig. 24),
position_error_log.png (|e| on a log scale: the mm-level final error), rover.png (the rover's
states), nmpc_time.png (Fig. 25, NMPC time per trigger; omitted when the NMPC never ran, see
:func:`omitted_figures`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uav_ugv.vehicles.params import QuadParams

SWITCH_STYLE = {"color": "k", "ls": ":", "lw": 1.0}


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def scenario_figures(d: dict) -> tuple[str, dict[str, str]]:
    """(scenario name, {figure key: the paper's figure label}) of a run."""
    scen = d.get("summary", {}).get("scenario", "")
    name = str(scen.get("name", "") if isinstance(scen, dict) else scen)
    long_range = np.isfinite(float(d["switch_time"])) or "long" in name
    if long_range:
        return name or "long-range", {"states": "Fig. 22", "inputs": "Fig. 23",
                                      "error": "Fig. 24", "nmpc": "Fig. 25", "path": "Fig. 17"}
    return name or "proximity", {"states": "Fig. 19", "inputs": "Fig. 20", "path": "Fig. 21",
                                 "error": "Fig. 24 (proximity case)", "nmpc": ""}


def omitted_figures(d: dict) -> list[str]:
    """Figures not drawn for this run, each with the reason (one sentence)."""
    if np.asarray(d["nmpc_solve_ms"]).size == 0:
        return ["nmpc_time.png: the NMPC never triggered (the quadcopter started within the "
                "switch distance, the LMPC alone docked it), so there is no NMPC time to plot."]
    return []


def _switch(ax, d, label: bool = False) -> None:
    st = float(d["switch_time"])
    if np.isfinite(st):
        ax.axvline(st, **SWITCH_STYLE, label="NMPC -> LMPC switch" if label else None)


def _finish(axs, d, ncol: int) -> None:
    """Grid, the NMPC -> LMPC switch line and the legend on every time axis."""
    for a in axs:
        a.grid(alpha=0.3)
        _switch(a, d, label=True)
        a.legend(fontsize=7, loc="upper right", ncol=ncol)


def _title(fig_label: str, what: str) -> str:
    return f"{what} (paper {fig_label})" if fig_label else what


def plot_all(d: dict, out: str | Path) -> list[Path]:
    """Write the PNGs of the npz dict ``d`` (``results.read_npz``) into ``out``."""
    plt = _plt()
    out = Path(out)
    t, xq, uq, xr = d["t"], d["quad_state"], d["quad_input"], d["rover_state"]
    scen, figs = scenario_figures(d)
    files = []

    fig, axs = plt.subplots(4, 1, figsize=(8, 9.5), sharex=True)
    rows = [("position p [m]", ("x", "y", "z (down)"), 1.0),
            ("velocity v [m/s]", ("u", "v", "w"), 1.0),
            ("attitude [deg]", ("roll φ", "pitch θ", "yaw ψ"), 180.0 / np.pi),
            ("body rate ω [rad/s]", ("p", "q", "r"), 1.0)]
    for i, (lab, comp, k) in enumerate(rows):
        for j in range(3):
            axs[i].plot(t, k * xq[:, 3 * i + j], label=comp[j])
        axs[i].set_ylabel(lab)
        _switch(axs[i], d, label=True)
        axs[i].legend(loc="upper right", fontsize=7, ncol=4)
        axs[i].grid(alpha=0.3)
    axs[-1].set_xlabel("time t [s]")
    fig.suptitle(_title(figs["states"], f"Quadcopter states, {scen} docking (NED, z down)"))
    files.append(_save(fig, out / "states.png", plt))

    fig, axs = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    axs[0].plot(t, uq[:, 0], label="thrust f_q")
    axs[0].axhline(QuadParams().f_max, color="r", ls="--", lw=0.8,
                   label=f"thrust limit {QuadParams().f_max:g} N")
    axs[0].set_ylabel("thrust f_q [N]")
    for j, c in enumerate("xyz"):
        axs[1].plot(t, uq[:, 1 + j], label=f"torque τ_{c}")
    axs[1].set_ylabel("torque τ_q [N m]")
    axs[1].set_xlabel("time t [s]")
    _finish(axs, d, ncol=4)
    fig.suptitle(_title(figs["inputs"], f"Quadcopter inputs, {scen} docking"))
    files.append(_save(fig, out / "inputs.png", plt))

    files.append(_trajectory(plt, d, out / "trajectory.png", scen, figs["path"]))

    err = xq[:, :3] - d["dock_point"]
    fig, ax = plt.subplots(figsize=(8, 4))
    for j, c in enumerate(("x", "y", "z (down)")):
        ax.plot(t, err[:, j], label=f"e_{c}")
    ax.set_ylabel("error e = p_quad - p_dock [m]")
    ax.set_xlabel("time t [s]")
    _switch(ax, d, label=True)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(_title(figs["error"], f"Position error to the dock point, {scen} docking"))
    files.append(_save(fig, out / "position_error.png", plt))

    fig, ax = plt.subplots(figsize=(8, 4))
    floor = 1e-5
    ax.semilogy(t, np.maximum(np.linalg.norm(err, axis=1), floor), "k", label="|e|")
    for j, c in enumerate(("x", "y", "z")):
        ax.semilogy(t, np.maximum(np.abs(err[:, j]), floor), lw=0.8, label=f"|e_{c}|")
    final = float(np.linalg.norm(err[-1]))
    ax.axhline(final, color="C3", ls="--", lw=0.8, label=f"final |e| = {1000 * final:.1f} mm")
    _switch(ax, d, label=True)
    ax.set_ylabel("position error [m] (log)")
    ax.set_xlabel("time t [s]")
    ax.legend(fontsize=7, ncol=3)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(f"Position error magnitude, {scen} docking (log scale)")
    files.append(_save(fig, out / "position_error_log.png", plt))

    fig, axs = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    axs[0].plot(t, xr[:, 0], label="x_r")
    axs[0].plot(t, xr[:, 1], label="y_r")
    axs[0].set_ylabel("position [m]")
    axs[1].plot(t, np.degrees(xr[:, 2]), label="heading ψ_r")
    axs[1].set_ylabel("heading ψ_r [deg]")
    axs[2].plot(t, xr[:, 3], label="speed v_r [m/s]")
    axs[2].plot(t, xr[:, 4], label="yaw rate ω_r [rad/s]")
    axs[2].set_ylabel("v_r [m/s], ω_r [rad/s]")
    axs[2].set_xlabel("time t [s]")
    _finish(axs, d, ncol=3)
    fig.suptitle(f"Rover states, {scen} docking (NED)")
    files.append(_save(fig, out / "rover.png", plt))

    if not omitted_figures(d):
        files.append(_nmpc_time(plt, d, out / "nmpc_time.png", scen, figs["nmpc"]))
    return files


def _trajectory(plt, d: dict, path: Path, scen: str, fig_label: str) -> Path:
    xq, xr = d["quad_state"], d["rover_state"]
    up = np.column_stack([xq[:, 0], xq[:, 1], -xq[:, 2]])  # height = -z (NED)
    rover = np.column_stack([xr[:, 0], xr[:, 1], np.zeros(len(xr))])
    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*up.T, label="quadcopter")
    ax.plot(*rover.T, label="rover")
    ax.scatter(*up[0], marker="^", color="C0", s=40, label="quadcopter start")
    ax.scatter(*up[-1], marker="s", color="C0", s=40, label="quadcopter end")
    ax.scatter(*rover[0], marker="^", color="C1", s=40, label="rover start")
    ax.scatter(*rover[-1], marker="s", color="C1", s=40, label="rover end")
    step = max(1, len(up) // 25)
    yaw = xq[::step, 8]
    span = np.ptp(np.vstack([up, rover]), axis=0)
    ax.quiver(*up[::step].T, np.cos(yaw), np.sin(yaw), np.zeros_like(yaw),
              length=0.06 * float(max(span.max(), 0.5)), color="C3", label="heading u1")
    ax.set_box_aspect(np.maximum(span, 0.02 * max(span.max(), 1e-3)))  # true aspect
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("height [m]")
    ax.locator_params(axis="z", nbins=3)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(_title(fig_label, f"Trajectories, {scen} docking"))
    return _save(fig, path, plt)


def _nmpc_time(plt, d: dict, path: Path, scen: str, fig_label: str) -> Path:
    tt, ms = np.asarray(d["nmpc_trigger_t"]), np.asarray(d["nmpc_solve_ms"])
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.stem(tt, ms, markerfmt=".", basefmt=" ", label="solve time per trigger")
    ax.axhline(float(np.median(ms)), color="C2", ls="--", lw=1.0,
               label=f"median {np.median(ms):.1f} ms")
    if tt.size > 1:  # the next trigger comes one control horizon later: the real-time budget
        budget = 1000.0 * float(np.median(np.diff(tt)))
        ax.axhline(budget, color="r", ls="-.", lw=1.0,
                   label=f"target: re-trigger period {budget:.0f} ms")
    _switch(ax, d, label=True)
    ax.set_ylabel("NMPC solve time [ms]")
    ax.set_xlabel("trigger time t [s]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(_title(fig_label, f"NMPC computation time, {scen} docking"))
    return _save(fig, path, plt)


def _save(fig, path: Path, plt) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
