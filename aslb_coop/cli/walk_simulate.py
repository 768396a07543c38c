"""Hook of ``aslb-coop walk --simulate [--control wbc|ff|ff+pd|ff+pd+att]``.

``--control wbc`` (the default) runs the online closed-loop controller
(:mod:`aslb_coop.cli.walk_closed`); this module holds the flags of both and the open-loop replay.

Used by :mod:`aslb_coop.cli.walk`: ``add_simulate_arguments`` in ``configure``; after the plan is
written, ``simulate_walk(args, out / "walk.npz")`` (``{}`` without ``--simulate``) returns the
keys that join the ``--json`` summary.

``simulate_walk`` (open loop; no ``--control`` means ff+pd here) rolls the plan out
(``aslb_coop.simulate.rollout``), adds the ``sim_*`` trajectories to the given walk.npz
(atomically, plan keys untouched) and returns the keys to merge into the JSON summary:
simulated_mean_body_velocity [vx, vy, vz], velocity_error_rms, max_foot_slip_m, fell,
min_normal_force_n and ``simulation`` (every SimResult scalar).
With ``--replan`` the loop is closed: every step is replanned from the simulated state
(:mod:`aslb_coop.simulate.online`) instead of replaying the open-loop plan.
Failures raise package exceptions (one-line CLI errors), never tracebacks.
This module imports nothing heavy at import time.
"""

from __future__ import annotations

import argparse
from pathlib import Path

CONTROLS = ("wbc", "ff", "ff+pd", "ff+pd+att")
SUMMARY_KEYS = ("simulated_mean_body_velocity", "velocity_error_rms", "max_foot_slip_m", "fell",
                "min_normal_force_n", "loop_closure_residual_max", "forward_speed_ratio",
                "steps_completed")


def add_simulate_arguments(parser: argparse.ArgumentParser) -> None:
    """Add --simulate, --control, --engine, --push, --noise, --seed, --terrain, --sim-dt and
    the open-loop gains to the ``walk`` parser."""
    g = parser.add_argument_group("physics simulation")
    g.add_argument("--simulate", action="store_true",
                   help="walk in physics with the six joint torques only (see --control)")
    g.add_argument("--control", choices=CONTROLS, default=None,
                   help="wbc (default): the online closed-loop controller (H-LIP steps, "
                        "cooperative whole-body QP); open-loop replays of the plan: planned "
                        "torques alone (ff), plus joint PD (ff+pd), plus the stance-leg "
                        "attitude servo and foot placement (ff+pd+att)")
    g.add_argument("--engine", default=None, metavar="NAME",
                   help="wbc: physics engine, pinocchio (default) or mujoco")
    g.add_argument("--push", action="append", default=None, metavar="FX,FY,FZ@T+D",
                   help="wbc: world-frame force [N] on the body from T [s] for D [s] "
                        "(repeatable), e.g. 0,8,0@2.0+0.1")
    g.add_argument("--noise", type=float, default=None, metavar="SIGMA",
                   help="wbc: std of the measured state [m, rad; rates m/s, rad/s] (default 0)")
    g.add_argument("--seed", type=int, default=None,
                   help="wbc: seed of the noise, the sensors and the model error")
    g.add_argument("--sensors", default=None, metavar="SPEC",
                   help="wbc: 'ideal' (the engine's state, default) or 'default' (IMU, "
                        "encoders and the base estimator; 'default,KEY=VALUE,...' to change a "
                        "parameter, see aslb_coop.control.sensors)")
    g.add_argument("--mass-error", type=float, default=None, metavar="E",
                   help="wbc: the controller's link masses off by up to +-E (fraction, e.g. "
                        "0.1) and its CoMs by up to +-1 cm (see --com-error), seeded")
    g.add_argument("--com-error", type=float, default=None, metavar="M",
                   help="wbc: with --mass-error, the CoM error bound [m] (default 0.01)")
    g.add_argument("--motor-delay", type=int, default=None, metavar="TICKS",
                   help="wbc: torque commands applied TICKS control ticks late")
    g.add_argument("--friction", default=None, metavar="COULOMB,VISCOUS",
                   help="wbc: joint friction in the engine [N m, N m s/rad], e.g. 0.05,0.02")
    g.add_argument("--friction-compensation", type=float, default=None, metavar="F",
                   help="wbc: the controller adds F x the friction model at its measured "
                        "joint rates (an identified model; default 0)")
    g.add_argument("--controller-mu", type=float, default=None, metavar="MU",
                   help="wbc: the friction coefficient the controller assumes (default: the "
                        "engine's --mu)")
    g.add_argument("--terrain", default=None, metavar="SPEC",
                   help="wbc: the ground the controller is not told: flat (default), "
                        "rough:AMP[:SEED[:LENGTH]] [m] (SEED default: --seed), "
                        "slope:DEG[:HEADING_DEG] or step:DZ@D [m] "
                        "(see aslb_coop.engines.terrain)")
    g.add_argument("--trunk-path", action="store_true",
                   help="wbc, bipeds: the horizontal trunk task toward the commanded velocity "
                        "and path, the per-step speed integral at half its critical gain "
                        "(aslb_coop.control.trunk_path; off by default)")
    g.add_argument("--sim-dt", type=float, default=1e-3, metavar="H",
                   help="simulation time step [s], at most dt/10 (default 0.001)")
    g.add_argument("--kp", type=float, default=None,
                   help="PD stiffness for every active joint [N m/rad] (default 30)")
    g.add_argument("--kd", type=float, default=None,
                   help="PD damping for every active joint [N m s/rad] (default 1)")
    g.add_argument("--att-kp", type=float, default=None, metavar="KP",
                   help="ff+pd+att: attitude stiffness [1/s^2] (default 100)")
    g.add_argument("--att-kd", type=float, default=None, metavar="KD",
                   help="ff+pd+att: attitude damping [1/s] (default 20)")
    g.add_argument("--foot-gain", type=float, default=None, metavar="S",
                   help="ff+pd+att: Raibert foot-placement gain [s] (default 0.3; 0 = off)")
    g.add_argument("--replan", action="store_true",
                   help="with --simulate: close the loop, replanning every step from the "
                        "simulated state (the sim_* arrays then belong to that closed loop)")


def write_sim_arrays(npz_path: Path, arrays: dict) -> None:
    import numpy as np

    from coop_common.io import atomic_output_file

    with np.load(npz_path, allow_pickle=False) as z:
        data = {k: z[k] for k in z.files if not k.startswith("sim_")}
    data.update(arrays)
    with atomic_output_file(npz_path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, **data)


def simulate_walk(args: argparse.Namespace, walk_result_or_npz_path, npz_path=None) -> dict:
    """Run the rollout if ``args.simulate``; return the summary keys (``{}`` otherwise).

    ``walk_result_or_npz_path``: path to walk.npz (its ``sim_*`` keys are then (re)written) or
    an in-memory plan (mapping/result object; give ``npz_path`` to also write the arrays).
    """
    if not getattr(args, "simulate", False):
        return {}
    import numpy as np

    from aslb_coop.errors import InputError
    from aslb_coop.simulate.online import replan_plan
    from aslb_coop.simulate.rollout import RolloutConfig, rollout

    h = float(getattr(args, "sim_dt", 1e-3))
    if not np.isfinite(h) or h <= 0:
        raise InputError(f"--sim-dt must be > 0, got {h}")
    for name in ("kp", "kd"):
        val = getattr(args, name, None)
        if val is not None and not (np.isfinite(val) and val >= 0):
            raise InputError(f"--{name} must be finite and >= 0, got {val}")
    src = walk_result_or_npz_path
    if isinstance(src, str | Path):
        npz_path = Path(src) if npz_path is None else npz_path
    control = getattr(args, "control", None) or "ff+pd"
    cfg = RolloutConfig(h=h, mu=getattr(args, "mu", None), kp=getattr(args, "kp", None),
                        kd=getattr(args, "kd", None), attitude=_attitude_gains(args, control))
    if getattr(args, "replan", False):
        if control == "ff+pd+att":
            raise InputError("--replan supports --control ff or ff+pd, not ff+pd+att")
        res, stop = replan_plan(src, control, cfg)
    else:
        res, stop = rollout(src, control, config=cfg), None
    if npz_path is not None:
        write_sim_arrays(Path(npz_path), res.npz_arrays())
    summary = res.summary()
    out = {k: summary[k] for k in SUMMARY_KEYS}
    out["simulation"] = summary
    if stop is not None:
        out["simulation"]["replanned"] = True
        out["simulation"]["replan_stop"] = stop
    return out


def check_simulate_arguments(args: argparse.Namespace, plan_dt: float) -> None:
    """Refuse bad simulation flags before any planning (InputError, one line)."""
    import math

    from aslb_coop.cli.walk_closed import CLOSED_LOOP_FLAGS, OPEN_LOOP_FLAGS, flag_names
    from aslb_coop.errors import InputError

    if not getattr(args, "simulate", False):
        given = flag_names(args, ("control", *CLOSED_LOOP_FLAGS, *OPEN_LOOP_FLAGS))
        if given:
            raise InputError(f"{', '.join(given)}: needs --simulate")
        return
    h = float(args.sim_dt)
    if not (math.isfinite(h) and 0 < h <= plan_dt / 10 + 1e-12):
        raise InputError(f"--sim-dt must be in (0, dt/10 = {plan_dt / 10:g} s], got {args.sim_dt}")
    if (args.control or "wbc") == "wbc":
        return  # checked with the engine by walk_closed.prepare_closed_loop
    given = flag_names(args, CLOSED_LOOP_FLAGS)
    if given:
        raise InputError(f"{', '.join(given)}: only for --control wbc")
    for flag in ("kp", "kd"):
        val = getattr(args, flag, None)
        if val is not None and not (math.isfinite(val) and val >= 0):
            raise InputError(f"--{flag} must be a finite number >= 0, got {val}")
    control = args.control or "ff+pd"
    if getattr(args, "replan", False) and control == "ff+pd+att":
        raise InputError("--replan supports --control ff or ff+pd, not ff+pd+att")
    _attitude_gains(args, control)


def _attitude_gains(args: argparse.Namespace, control: str):
    """AttitudeGains from --att-kp/--att-kd/--foot-gain (InputError if not finite >= 0)."""
    import math

    from aslb_coop.errors import InputError
    from aslb_coop.simulate.attitude import AttitudeGains

    given = {"kp": getattr(args, "att_kp", None), "kd": getattr(args, "att_kd", None),
             "foot_gain": getattr(args, "foot_gain", None)}
    flag = {"kp": "--att-kp", "kd": "--att-kd", "foot_gain": "--foot-gain"}
    for k, val in given.items():
        if val is not None and not (math.isfinite(val) and val >= 0):
            raise InputError(f"{flag[k]} must be finite and >= 0, got {val}")
    if control != "ff+pd+att":
        return None
    return AttitudeGains(**{k: float(v) for k, v in given.items() if v is not None})


def fall_time(sim: dict) -> float | None:
    """Time of the fall [s] of a ``simulate_walk`` result, None if it did not fall."""
    summary = sim.get("simulation", {})
    if not sim.get("fell"):
        return None
    t = summary.get("duration_s")
    return None if t is None else float(t)


def summary_line(sim: dict, control: str) -> str:
    """One tidy line: speed, ratio to the plan, tracking, slip, and the fall (time, reason)."""
    u = ", ".join(f"{x:.3f}" for x in sim["simulated_mean_body_velocity"])
    summary = sim.get("simulation", {})
    ratio = sim.get("forward_speed_ratio")
    slip = sim.get("max_foot_slip_m")
    parts = [f"simulated ({control}): mean u_B = [{u}] m/s"]
    if ratio is not None:
        parts.append(f"{ratio:.2f} x the plan's forward speed")
    parts.append(f"velocity error rms {sim['velocity_error_rms']:.3f} m/s")
    if slip is not None:
        parts.append(f"max slip {1000 * slip:.1f} mm")
    if sim.get("fell"):
        t = fall_time(sim)
        reason = str(summary.get("fall_reason") or "").split(" at t =")[0]
        parts.append(f"FELL at t = {t:.2f} s ({reason})" if t is not None else "FELL")
    else:
        parts.append(f"no fall in {summary.get('duration_s', float('nan')):.2f} s")
    return "; ".join(parts)


def write_sim_figure(npz_path: Path, sim: dict, path: Path) -> Path:
    """The plan-vs-simulation figure of a walk.npz with ``sim_*`` arrays."""
    import json

    import numpy as np

    from aslb_coop.walking.plan_vs_sim import plan_vs_sim_figure, tracks_from_walk

    with np.load(npz_path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    plan, run = tracks_from_walk(arrays, fall_time(sim))
    u_ref = np.asarray(json.loads(str(arrays["config_json"])).get("u_ref", [0, 0, 0]), float)
    control = sim.get("simulation", {}).get("control", "")
    title = "Walk: plan vs forward-dynamics simulation" + (f" ({control})" if control else "")
    return plan_vs_sim_figure(plan, [run] if run is not None else [], path, u_ref, title)
