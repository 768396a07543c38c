"""Hook of ``aslb-coop walk --simulate --control wbc``: the online closed-loop controller.

Used by :mod:`aslb_coop.cli.walk`: ``prepare_closed_loop(args)`` (before anything is written:
the engine is built and every flag checked, InputError on bad input), then
``closed_loop_walk(prepared)``, :func:`aslb_coop.control.walk_record.closed_loop_arrays` (the
``sim_*`` keys written into walk.npz) and ``closed_loop_summary(res, plan_summary)`` (the keys
merged into ``--json``).

The controller (:mod:`aslb_coop.control`) reads the engine's state only; the plan in walk.npz
is the paper's open-loop chain of QPs, written beside the simulation for comparison.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

#: flags of the open-loop replay that the closed loop does not use
OPEN_LOOP_FLAGS = ("kp", "kd", "att_kp", "att_kd", "foot_gain", "replan")
#: flags of the closed loop that the open-loop replay does not use
CLOSED_LOOP_FLAGS = ("engine", "push", "noise", "seed", "sensors", "mass_error", "com_error",
                     "motor_delay", "friction", "friction_compensation", "controller_mu",
                     "terrain", "trunk_path")


@dataclass
class PreparedWalk:
    """A checked closed-loop walk: its configuration and the engine it runs in."""

    config: Any
    engine: Any


def flag_names(args: argparse.Namespace, names: tuple[str, ...]) -> list[str]:
    """``--flag`` spellings of the given ``names`` that were set on the command line."""
    return [f"--{n.replace('_', '-')}" for n in names
            if getattr(args, n, None) not in (None, False)]


def prepare_closed_loop(args: argparse.Namespace, vref) -> PreparedWalk:
    """Check the closed-loop flags and build the engine (InputError, one line); ``vref``:
    the checked u_ref (3,) [m/s] in F_I; ``--yaw-rate`` [rad/s] within the biped range."""
    from aslb_coop.cli.walk_args import yaw_rate
    from aslb_coop.control import ClosedLoopConfig, GaitConfig
    from aslb_coop.control.commands import (
        POINT_FOOT_BIPED_LIMITS,
        Command,
        CommandLimits,
        check_command,
    )
    from aslb_coop.engines import make_engine

    w = yaw_rate(args)
    inf = float("inf")  # the velocity itself: the plan's reachable range (check_vref)
    check_command(Command(yaw_rate=w), CommandLimits(inf, inf, POINT_FOOT_BIPED_LIMITS.yaw_rate),
                  "the ASLB")
    opts = closed_loop_options(args)
    u_ref = (float(vref[0]), float(vref[1]), float(vref[2]))
    cfg = ClosedLoopConfig(steps=int(args.steps),
                           gait=gait_options(args, GaitConfig(u_ref=u_ref, yaw_rate=w)), **opts)
    engine = make_engine(args.engine or "pinocchio", mu=float(args.mu), h=float(args.sim_dt),
                         **engine_options(args))
    return PreparedWalk(cfg, engine)


def gait_options(args: argparse.Namespace, gait):
    """``gait`` with the gait flags applied: ``--trunk-path``
    (:func:`aslb_coop.control.trunk_path.with_trunk_path`)."""
    if not getattr(args, "trunk_path", None):
        return gait
    from aslb_coop.control.trunk_path import with_trunk_path

    return with_trunk_path(gait)


def engine_options(args: argparse.Namespace) -> dict:
    """The engine keywords of the closed-loop flags: ``--terrain`` (rough ground without a
    seed takes ``--seed``; InputError, one line)."""
    from aslb_coop.engines.terrain import parse_terrain

    spec = getattr(args, "terrain", None)
    if spec is None:
        return {}
    seed = getattr(args, "seed", None)
    return {"terrain": parse_terrain(spec).with_seed(0 if seed is None else int(seed))}


def closed_loop_options(args: argparse.Namespace) -> dict:
    """The :class:`~aslb_coop.control.ClosedLoopConfig` keywords of the closed-loop flags
    (noise, seed, pushes, sensors, model error, actuators, the controller's mu); InputError
    (one line) for an open-loop flag or a bad value."""
    import math

    from aslb_coop.control import parse_push
    from aslb_coop.control.model_error import ModelError
    from aslb_coop.control.sensors import parse_sensors
    from aslb_coop.engines.actuators import ActuatorParams
    from aslb_coop.errors import InputError

    given = flag_names(args, OPEN_LOOP_FLAGS)
    if given:
        raise InputError(f"{', '.join(given)}: only for the open-loop --control ff, ff+pd or "
                         "ff+pd+att")
    noise = 0.0 if args.noise is None else float(args.noise)
    if not (math.isfinite(noise) and noise >= 0):
        raise InputError(f"--noise must be a finite number >= 0 [m, rad], got {args.noise}")
    seed = 0 if args.seed is None else int(args.seed)
    pushes = tuple(parse_push(p) for p in (args.push or ()))
    out: dict = {"noise": noise, "seed": seed, "pushes": pushes}
    if getattr(args, "sensors", None) is not None:
        out["sensors"] = parse_sensors(args.sensors)
    if getattr(args, "com_error", None) is not None and getattr(args, "mass_error", None) is None:
        raise InputError("--com-error: needs --mass-error")
    if getattr(args, "mass_error", None) is not None:
        com = 0.01 if args.com_error is None else float(args.com_error)
        if not (math.isfinite(args.mass_error) and 0 <= args.mass_error < 1):
            raise InputError(f"--mass-error must be a fraction in [0, 1), got {args.mass_error}")
        if not (math.isfinite(com) and com >= 0):
            raise InputError(f"--com-error must be a finite number >= 0 [m], got {com}")
        out["model_error"] = ModelError(float(args.mass_error), com, seed)
    delay, fr = getattr(args, "motor_delay", None), getattr(args, "friction", None)
    if delay is not None or fr is not None:
        fc, fv = parse_friction(fr) if fr is not None else (0.0, 0.0)
        if delay is not None and delay < 0:
            raise InputError(f"--motor-delay must be >= 0 control ticks, got {delay}")
        out["actuators"] = ActuatorParams(delay=int(delay or 0), coulomb=fc, viscous=fv)
    comp = getattr(args, "friction_compensation", None)
    if comp is not None:
        if not (math.isfinite(comp) and 0 <= comp <= 1):
            raise InputError(f"--friction-compensation must be in [0, 1], got {comp}")
        if fr is None:
            raise InputError("--friction-compensation: needs --friction")
        out["friction_compensation"] = float(comp)
    mu = getattr(args, "controller_mu", None)
    if mu is not None:
        if not (math.isfinite(mu) and mu > 0):
            raise InputError(f"--controller-mu must be a finite number > 0, got {mu}")
        out["controller_mu"] = float(mu)
    return out


def parse_friction(text: str) -> tuple[float, float]:
    """'COULOMB,VISCOUS' [N m, N m s/rad], both finite and >= 0."""
    import math

    from aslb_coop.errors import InputError

    try:
        fc, fv = (float(x) for x in str(text).split(","))
    except ValueError:
        fc = fv = float("nan")
    if not (math.isfinite(fc) and math.isfinite(fv) and fc >= 0 and fv >= 0):
        raise InputError(f"--friction must be 'COULOMB,VISCOUS': two finite numbers >= 0 "
                         f"[N m, N m s/rad], got '{text}'")
    return fc, fv


def closed_loop_walk(prepared: PreparedWalk, quiet: bool = False):
    """Run the walk: a :class:`aslb_coop.control.ClosedLoopResult` (progress on a terminal's
    stderr unless ``quiet``)."""
    from aslb_coop.cli.progress import walk_progress
    from aslb_coop.control import walk_closed_loop

    with walk_progress(prepared.config.steps, quiet=quiet) as progress:
        return walk_closed_loop(prepared.config, prepared.engine, progress=progress)


def metric_window(arrays: dict) -> slice:
    """Samples of steps 3..end: from the touchdown that ends step 2 to the last touchdown
    (the start of the walk when fewer than 3 steps were made), as the controller measures."""
    import numpy as np

    from aslb_coop.control.closed_loop_walk import PHASE_CODE
    from aslb_coop.control.walk_record import touchdown_indices

    td = touchdown_indices(arrays["phase"])
    walking = np.flatnonzero(np.asarray(arrays["phase"]) != PHASE_CODE["start"])
    a = td[1] if len(td) >= 3 else (int(walking[0]) if walking.size else 0)
    b = td[-1] if td and td[-1] > a else len(arrays["t"]) - 1
    return slice(a, b + 1)


def closed_loop_summary(res, plan_summary: dict) -> dict:
    """The ``--json`` keys of a closed-loop walk: every metric of the result, plus the keys of
    the open-loop replay measured on the same window (steps 3..end)."""
    import numpy as np

    from aslb_coop.control.closed_loop_walk import PHASE_CODE
    from aslb_coop.simulate.model import evaluate_positions
    from aslb_coop.simulate.rollout import aslb_sim_model

    a = res.arrays
    m = res.metrics()
    w = metric_window(a)
    t, v = a["t"], a["v"]
    u_b = v[w, :3].mean(axis=0) if t[w].size else np.full(3, np.nan)
    u_ref = np.asarray(res.u_ref, float)
    ss = (np.asarray(a["phase"]) == PHASE_CODE["ss"]) & a["contact"].any(axis=1)
    stance_fz = a["force"][:, :, 2].max(axis=1)  # the loaded foot of a single support
    sim = aslb_sim_model(0.0)
    res_cl = max((float(np.abs(evaluate_positions(sim, x)[2]).max()) for x in a["q"][::10]),
                 default=float("nan"))
    plan_vx = (plan_summary.get("mean_body_velocity") or [float("nan")])[0]
    v_w = m["simulated_mean_velocity_world"]
    old = {
        "simulated_mean_body_velocity": [float(x) for x in u_b],
        "min_normal_force_n": float(stance_fz[ss].min()) if ss.any() else float("nan"),
        "loop_closure_residual_max": res_cl,
        "forward_speed_ratio": (float(v_w[0] / plan_vx) if plan_vx and abs(plan_vx) > 1e-9
                                else float("nan")),
    }
    m["simulated_duration_s"] = m.pop("duration_s")  # duration_s stays the plan's
    out = {**m, **old, "control": "wbc", "u_ref": [float(x) for x in u_ref],
           "plan_lateral_drift_m": plan_summary.get("lateral_drift_m")}
    out["simulation"] = {k: val for k, val in out.items()}
    return out
