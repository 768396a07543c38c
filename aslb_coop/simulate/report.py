"""Plan-vs-simulation report: both control modes, the plan's full-model residual, a figure.

``python -m aslb_coop.simulate.report WALK_NPZ [--out DIR]`` prints a JSON object and writes
``DIR/simulation.png`` (u_B plan vs simulation, body tilt, ground normal forces).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

from aslb_coop.simulate.diagnose import plan_consistency
from aslb_coop.simulate.plan import load_plan
from aslb_coop.simulate.rollout import RolloutConfig, aslb_sim_model, rollout


def tilt_series(q: np.ndarray) -> np.ndarray:
    """Body tilt [deg]: angle between F_B's y axis and the world vertical, per configuration."""
    out = np.empty(q.shape[0])
    for i, qk in enumerate(q):
        R = pin.Quaternion(qk[6], qk[3], qk[4], qk[5]).toRotationMatrix()
        out[i] = np.degrees(np.arccos(np.clip(R[2, 1], -1.0, 1.0)))
    return out


RUNS = (("ff", "none"), ("ff+pd", "none"), ("ff+pd", "rotation"), ("ff+pd", "pose"))


def compare(plan_src, runs=RUNS, config: RolloutConfig | None = None, online=()):
    """Run every (control, assist) pair on the plan.

    ``online``: control modes also run in closed loop (replanning each step, needs the npz's
    config_json). Returns ({'plan', 'consistency', name: summary}, plan, {name: SimResult})."""
    plan = load_plan(plan_src)
    sim = aslb_sim_model()
    out: dict = {"plan": {"duration_s": float(plan.t[-1]),
                          "steps": int(plan.phase_starts().size),
                          "mean_body_velocity": [float(x) for x in
                                                 plan.body_velocity[plan.averaging_window()]
                                                 .mean(axis=0)]}}
    try:
        out["consistency"] = plan_consistency(plan, sim).summary()
    except Exception as err:  # noqa: BLE001  (a diagnostic; report, do not stop)
        out["consistency"] = {"error": str(err)}
    results = {}
    base = config or RolloutConfig()
    for mode, assist in runs:
        name = mode if assist == "none" else f"{mode}/{assist}"
        cfg = RolloutConfig(**{**base.__dict__, "assist": assist})
        res = rollout(plan, mode, config=cfg, sim=aslb_sim_model())
        results[name] = res
        s = res.summary()
        s["max_tilt_deg"] = float(tilt_series(res.arrays["sim_q"]).max()) \
            if res.arrays["sim_q"].size else None
        out[name] = s
    if online:
        from aslb_coop.simulate.online import replan_plan

        for mode in online:
            res, stop = replan_plan(plan_src, mode, base)
            s = res.summary()
            s["replan_stop"] = stop
            s["max_tilt_deg"] = float(tilt_series(res.arrays["sim_q"]).max()) \
                if res.arrays["sim_q"].size else None
            results[f"{mode}/replan"] = res
            out[f"{mode}/replan"] = s
    return out, plan, results


def figure(plan, results: dict, path: Path) -> None:
    """u_B (x, z) plan vs simulations, tilt, normal forces."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    ax[0].step(plan.t, plan.body_velocity[:, 0], where="post", color="k", label="plan u_x")
    ax[0].step(plan.t, plan.body_velocity[:, 2], where="post", color="0.5", label="plan u_z")
    for mode, res in results.items():
        a = res.arrays
        ax[0].plot(a["sim_t"], a["sim_body_velocity"][:, 0], label=f"{mode} u_x")
        ax[0].plot(a["sim_t"], a["sim_body_velocity"][:, 2], ls="--", label=f"{mode} u_z")
        ax[1].plot(a["sim_t"], tilt_series(a["sim_q"]), label=mode)
        ax[2].plot(a["sim_t"], a["sim_contact_forces"][:, :, 1].sum(axis=1), label=mode)
    ax[0].set_ylabel("u_B [m/s] (F_B)")
    ax[1].set_ylabel("body tilt [deg]")
    ax[2].set_ylabel("total normal force [N]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.grid(True, alpha=0.3)
        a.legend(fontsize=7, ncol=3)
    fig.suptitle("Walk plan replayed in forward dynamics: body velocity, tilt, normal force")
    fig.tight_layout()
    from coop_common.io import atomic_output_file

    with atomic_output_file(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


ROWS = (
    ("fell", "fell", "{}"), ("fall_reason", "fall", "{}"),
    ("duration_s", "simulated [s]", "{:.2f}"),
    ("steps_completed", "steps completed", "{}"), ("touchdowns", "touchdowns", "{}"),
    ("simulated_mean_body_velocity", "mean u_B sim [m/s]", "vec"),
    ("forward_speed_ratio", "sim / plan forward speed", "{:.2f}"),
    ("velocity_error_rms", "u_B velocity error rms [m/s]", "{:.3f}"),
    ("max_foot_slip_m", "max slip per stance [mm]", "mm"),
    ("min_stance_normal_force_n", "min stance normal force [N]", "{:.1f}"),
    ("max_tilt_deg", "max body tilt [deg]", "{:.1f}"),
    ("torque_saturation_fraction", "steps with a torque at 12 N m", "{:.0%}"),
    ("assist_force_rms_n", "assist force rms [N]", "{:.1f}"),
    ("assist_moment_rms_nm", "assist moment rms [N m]", "{:.2f}"),
    ("loop_closure_residual_max", "loop-closure residual [m]", "{:.1e}"),
)


def markdown(out: dict) -> str:
    """The comparison as a markdown table (one column per run)."""
    names = [k for k in out if k not in ("plan", "consistency")]

    def fmt(v, f):
        if v is None:
            return "-"
        if f == "vec":
            return "[" + ", ".join(f"{x:.3f}" if x is not None else "-" for x in v) + "]"
        if f == "mm":
            return f"{1e3 * v:.1f}"
        return f.format(v) if not isinstance(v, str) else v.replace("|", "/")

    lines = ["| | " + " | ".join(f"`{n}`" for n in names) + " |",
             "|---" * (len(names) + 1) + "|"]
    for key, label, f in ROWS:
        lines.append(f"| {label} | " + " | ".join(fmt(out[n].get(key), f) for n in names) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m aslb_coop.simulate.report")
    p.add_argument("walk_npz")
    p.add_argument("--out", default=None, help="folder for simulation.png")
    p.add_argument("--kp", type=float, default=None)
    p.add_argument("--kd", type=float, default=None)
    p.add_argument("--replan", action="store_true", help="also the closed loop (ff, ff+pd)")
    p.add_argument("--md", action="store_true", help="print a markdown table instead of JSON")
    args = p.parse_args(argv)
    cfg = RolloutConfig(kp=args.kp, kd=args.kd)
    out, plan, results = compare(args.walk_npz, config=cfg,
                                 online=("ff", "ff+pd") if args.replan else ())
    if args.out:
        figure(plan, results, Path(args.out) / "simulation.png")
    if args.md:
        print(markdown(out))
    else:
        json.dump(out, sys.stdout, indent=1)
        print()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
