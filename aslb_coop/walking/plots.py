"""PNG plots in the spirit of the paper's Figures 10-15 (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

from aslb_coop.walking.results import WalkResult


def write_plots(res: WalkResult, out: str | Path) -> list[Path]:
    """Write fig10..fig15 PNGs into ``out``; returns the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    paths = []
    for s, (fa, fb) in enumerate((("fig10_step1_trajectories", "fig11_step1_force"),
                                  ("fig12_step2_trajectories", "fig13_step2_force"))):
        if s >= len(res.step_Nn):
            break
        fig, ax = plt.subplots(figsize=(5, 4))
        pc, ps = res.plan_contact[s], res.plan_swing[s]
        ax.plot(pc[:, 0], pc[:, 2], "o-", label="contact (planned)")
        ax.plot(ps[:, 0], ps[:, 2], "x--", label="swing (planned)")
        ax.plot([0], [0], "ko", label="F_B origin")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("z [m]")
        ax.set_title(f"step {s + 1}: Nn = {res.step_Nn[s]} (F_B, x-z)")
        ax.legend()
        paths.append(_save(fig, out / f"{fa}.png"))
        sel = res.step_index == s
        t = res.t[sel]
        fig, axs = plt.subplots(3, 1, figsize=(5, 6), sharex=True)
        for i, name in enumerate("xyz"):
            axs[i].plot(t, res.contact_force_nominal[sel, i], "-x", label="0F_C")
            axs[i].plot(t, res.contact_force[sel, i], "-o", label="optF_C")
            axs[i].set_ylabel(f"F_{name} [N]")
        axs[0].legend()
        axs[-1].set_xlabel("t [s]")
        paths.append(_save(fig, out / f"{fb}.png"))
    fig, axs = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
    axs[0].plot(res.t, res.body_velocity[:, 0], label="u_B,x")
    axs[0].plot(res.t, res.body_velocity[:, 2], label="u_B,z")
    axs[0].set_ylabel("u_B [m/s]")
    axs[0].legend()
    axs[1].plot(res.t, res.foot_right[:, 0], label="r_2,x")
    axs[1].plot(res.t, res.foot_left[:, 0], label="r_3,x")
    axs[1].set_ylabel("foot x in F_B [m]")
    axs[1].set_xlabel("t [s]")
    axs[1].legend()
    paths.append(_save(fig, out / "fig14_body_velocity.png"))
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(res.body_position[:, 0], res.body_position[:, 2], label="r_B")
    if len(res.footholds):
        ax.plot(res.footholds[:, 0], res.footholds[:, 2], "s", label="footholds")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("x [m] (F_I)")
    ax.set_ylabel("z [m] (F_I)")
    ax.legend()
    paths.append(_save(fig, out / "fig15_body_position.png"))
    return paths


def _save(fig, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


