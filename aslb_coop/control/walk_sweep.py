"""A walking Monte Carlo: randomised closed-loop walks, one CSV row each.

:func:`sample_walk_specs` draws, from one seed, each run's speed command, a push (magnitude
[N s/kg] up to ``push_max``, horizontal direction, start time in the walk's steady part), the
controller's model error (masses +-E, CoMs +-E/10 m, seeded), the ground's mu and its shape
(a :mod:`~aslb_coop.engines.terrain` spec; rough ground takes the run's seed unless the spec
fixes one), with optional motors (a delay [control ticks] and joint friction, partly
compensated by the controller: :mod:`aslb_coop.engines.actuators`);
:func:`run_walk` walks one spec with :func:`~aslb_coop.control.closed_loop_walk.walk_closed_loop`
in the given engine and never raises (a run that raises is an ``error`` row). A run succeeds
when it walks its steps without a fall and its mean heading-frame velocity is within
10 % + 5 mm/s of the command. The runner is :func:`coop_common.pool.run_pool`.
"""

from __future__ import annotations

import math
import os
import time
import traceback
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from aslb_coop.errors import InputError

#: a run's velocity tolerance: |v - u_ref| <= REL |u_ref| + ABS [m/s]
SPEED_TOL_REL, SPEED_TOL_ABS = 0.1, 0.005
#: the push starts in this window [s] (the start-up step is over by 1.5 s)
PUSH_WINDOW_S = (1.5, 3.5)


@dataclass(frozen=True)
class WalkSpec:
    """One randomised walk: the command [m/s], a push of ``push_per_kg`` [N s/kg] towards
    ``push_dir_deg`` (world, 0 = forward) from ``push_time_s`` for ``push_duration_s``, the
    controller's model error, the sensors (``default`` or ``ideal``), the ground's mu and
    terrain (its spec, the seed resolved), the motors' delay [control ticks] and joint
    friction (Coulomb [N m], viscous [N m s/rad]; all zero: ideal motors) and the fraction of
    it the controller compensates; ``trunk_path``: the gait with
    :func:`~aslb_coop.control.trunk_path.with_trunk_path`."""

    index: int
    robot: str
    engine: str
    seed: int
    steps: int
    vx: float
    vy: float
    push_per_kg: float
    push_dir_deg: float
    push_time_s: float
    push_duration_s: float
    mass_error: float
    sensors: str
    ground_mu: float
    terrain: str = "flat"
    motor_delay: int = 0
    friction_coulomb: float = 0.0
    friction_viscous: float = 0.0
    friction_compensation: float = 0.0
    trunk_path: bool = False

    @property
    def motors(self) -> bool:
        """Whether the motors are not ideal (a delay or joint friction)."""
        return bool(self.motor_delay or self.friction_coulomb or self.friction_viscous)

    def to_row(self) -> dict:
        return asdict(self)


INPUT_COLUMNS = list(WalkSpec.__dataclass_fields__)
RESULT_COLUMNS = ["status", "success", "completed", "steps_completed", "fell", "fall_reason",
                  "v_forward", "v_left", "velocity_error_rms", "estimator_velocity_rms",
                  "estimator_drift_percent", "max_torque_nm", "qp_failures", "wall_time_s",
                  "worker", "error"]
COLUMNS = INPUT_COLUMNS + RESULT_COLUMNS


def sample_walk_specs(n: int, seed: int, robot: str, engine: str = "mujoco", steps: int = 20,
                      speed: tuple[float, float] = (0.05, 0.15), push_max: float = 0.0,
                      mass_error: float = 0.0, sensors: str = "default",
                      ground_mu: tuple[float, float] = (0.7, 0.7), terrain: str = "flat",
                      motors: tuple[int, float, float, float] = (0, 0.0, 0.0, 0.0),
                      trunk_path: bool = False) -> list[WalkSpec]:
    """``n`` specs from ``seed`` (run k's own seed is ``seed * 100003 + k``, also the seed of
    rough ground whose spec has none); ``motors`` = (delay [ticks], Coulomb [N m], viscous
    [N m s/rad], compensated fraction [-])."""
    from aslb_coop.engines.terrain import parse_terrain

    if n < 1 or steps < 1:
        raise InputError(f"walk-sweep needs n >= 1 and steps >= 1, got {n} and {steps}")
    for name, v in (("push", push_max), ("mass error", mass_error)):
        if not (math.isfinite(v) and v >= 0):
            raise InputError(f"walk-sweep: the {name} must be finite and >= 0, got {v}")
    if mass_error >= 0.5:
        raise InputError(f"walk-sweep: the mass error must be < 0.5, got {mass_error}")
    if sensors not in ("default", "ideal"):
        raise InputError(f"--sensors must be default or ideal, got '{sensors}'")
    ground = parse_terrain(terrain)
    delay, coulomb, viscous, comp = motors
    if not (int(delay) >= 0 and all(math.isfinite(x) and x >= 0 for x in motors[1:])
            and comp <= 1.0):
        raise InputError("walk-sweep: the motor delay must be >= 0 ticks, the friction >= 0 "
                         f"and its compensation in [0, 1], got {motors}")
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n):
        out.append(WalkSpec(
            index=k, robot=robot, engine=engine, seed=seed * 100003 + k, steps=steps,
            vx=float(rng.uniform(*speed)), vy=0.0,
            push_per_kg=float(rng.uniform(0.0, push_max)) if push_max > 0 else 0.0,
            push_dir_deg=float(rng.uniform(-180.0, 180.0)),
            push_time_s=float(rng.uniform(*PUSH_WINDOW_S)), push_duration_s=0.1,
            mass_error=mass_error, sensors=sensors,
            ground_mu=float(rng.uniform(*ground_mu)),
            terrain=ground.with_seed(seed * 100003 + k).spec(), motor_delay=int(delay),
            friction_coulomb=float(coulomb), friction_viscous=float(viscous),
            friction_compensation=float(comp), trunk_path=bool(trunk_path)))
    return out


def walk_robot(robot: str, engine: str, ground_mu: float, u_ref: tuple[float, float, float],
               pushes_per_kg: Callable[[float], tuple] | None = None, terrain: str = "flat",
               trunk_path: bool = False, **config):
    """The closed-loop walk of ``robot`` ('aslb' or a profiled point-foot biped) in ``engine``
    on a ground of friction ``ground_mu`` and shape ``terrain`` (a spec), commanded ``u_ref``
    [m/s]; ``config``: the other :class:`~aslb_coop.control.closed_loop_walk.ClosedLoopConfig`
    fields; ``pushes_per_kg``: the robot's mass [kg] -> its pushes; ``trunk_path``: the gait
    with :func:`~aslb_coop.control.trunk_path.with_trunk_path`."""
    import pinocchio as pin

    from aslb_coop.control.closed_loop_walk import ClosedLoopConfig, walk_closed_loop
    from aslb_coop.control.gait import GaitConfig
    from aslb_coop.control.split_walk_robot import SplitWalkRobot, biped_gait
    from aslb_coop.control.trunk_path import with_trunk_path
    from aslb_coop.engines.factory import make_engine
    from aslb_coop.engines.terrain import parse_terrain
    from aslb_coop.robots.loading import load_model

    rb: Any = None if robot == "aslb" else SplitWalkRobot(robot)  # the config's model error
    if pushes_per_kg is not None:
        model = load_model("aslb") if rb is None else rb.model
        config["pushes"] = pushes_per_kg(pin.computeTotalMass(model))
    ground = parse_terrain(terrain)
    kw = {"terrain": ground} if not ground.flat else {}
    gait = GaitConfig(u_ref=u_ref) if rb is None else biped_gait(rb, u_ref=u_ref)
    cfg = ClosedLoopConfig(gait=with_trunk_path(gait) if trunk_path else gait, **config)
    if rb is None:
        return walk_closed_loop(cfg, make_engine(engine, mu=ground_mu, **kw))
    return walk_closed_loop(cfg, make_engine(engine, robot=robot, mu=ground_mu, **kw), rb)


def _walk(spec: WalkSpec):
    """The closed-loop result of ``spec`` (imports the controller lazily: worker processes)."""
    from aslb_coop.control.model_error import ModelError
    from aslb_coop.control.push import Push
    from aslb_coop.control.sensors import SensorParams
    from aslb_coop.engines.actuators import ActuatorParams

    def pushes(mass: float) -> tuple[Push, ...]:
        if spec.push_per_kg <= 0:
            return ()
        f = spec.push_per_kg * mass / spec.push_duration_s
        a = math.radians(spec.push_dir_deg)
        return (Push((f * math.cos(a), f * math.sin(a), 0.0), spec.push_time_s,
                     spec.push_duration_s),)

    err = ModelError(spec.mass_error, spec.mass_error / 10.0, spec.seed) \
        if spec.mass_error > 0 else None
    motors = ActuatorParams(spec.motor_delay, spec.friction_coulomb, spec.friction_viscous) \
        if spec.motors else None
    return walk_robot(spec.robot, spec.engine, spec.ground_mu, (spec.vx, spec.vy, 0.0), pushes,
                      spec.terrain, spec.trunk_path, steps=spec.steps, seed=spec.seed,
                      model_error=err,
                      sensors=SensorParams() if spec.sensors == "default" else None,
                      actuators=motors, friction_compensation=spec.friction_compensation)


def run_walk(spec: WalkSpec) -> dict:
    """One CSV row: the spec, the outcome, the estimator's errors; never raises."""
    row = spec.to_row()
    t0 = time.perf_counter()
    try:
        res = _walk(spec)
        v = np.asarray(res.simulated_mean_velocity_heading, float)
        done = (not res.fell) and res.steps_completed >= spec.steps
        tol = SPEED_TOL_REL * math.hypot(spec.vx, spec.vy) + SPEED_TOL_ABS
        est = res.estimator or {}
        row.update(status="ok", completed=done, steps_completed=res.steps_completed,
                   success=bool(done and np.hypot(v[0] - spec.vx, v[1] - spec.vy) <= tol),
                   fell=res.fell, fall_reason=res.fall_reason, v_forward=float(v[0]),
                   v_left=float(v[1]), velocity_error_rms=res.velocity_error_rms,
                   estimator_velocity_rms=est.get("velocity_rms", math.nan),
                   estimator_drift_percent=est.get("drift_percent", math.nan),
                   max_torque_nm=res.max_torque_nm, qp_failures=res.qp_failures, error="")
    except Exception as exc:  # a run that raises is a result too
        row.update(walk_failed(spec, exc))
    row["wall_time_s"] = time.perf_counter() - t0
    row["worker"] = f"{os.uname().nodename}:{os.getpid()}"
    return row


def walk_failed(spec: WalkSpec, exc: BaseException) -> dict:
    """The error row of a run that raised or whose worker died."""
    tb = traceback.extract_tb(exc.__traceback__)
    where = f" at {os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else ""
    return {**spec.to_row(), "status": "error", "success": False, "completed": False,
            "error": f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")[:500]}


#: a fall reason's kind: the first of these words in its text
FALL_KINDS = ("link", "base height", "controller", "engine", "no touchdown")


def fall_reasons(rows: list[dict]) -> dict[str, int]:
    """How many runs fell (or raised) for each kind of reason (:data:`FALL_KINDS`, 'error'
    for a run that raised, 'other')."""
    out: dict[str, int] = {}
    for r in rows:
        if r.get("status") != "ok":
            kind = "error"
        elif not r.get("fell"):
            continue
        else:
            text = str(r.get("fall_reason", ""))
            kind = next((k for k in FALL_KINDS if text.startswith(k)), "other")
        out[kind] = out.get(kind, 0) + 1
    return out


def summarise_walks(rows: list[dict], factors=("push_per_kg", "vx", "ground_mu")) -> dict:
    """Success rate overall and per level of each varying factor; the estimator's errors."""
    from coop_common.rows import groups

    def rate(rs):
        return sum(bool(r.get("success")) for r in rs) / max(len(rs), 1)

    ok = [r for r in rows if r.get("status") == "ok"]
    est_v = [r["estimator_velocity_rms"] for r in ok
             if math.isfinite(float(r.get("estimator_velocity_rms", math.nan)))]
    out = {"n": len(rows), "success": sum(bool(r.get("success")) for r in rows),
           "success_rate": rate(rows), "falls": sum(bool(r.get("fell")) for r in ok),
           "errors": len(rows) - len(ok),
           "estimator_velocity_rms_max": max(est_v) if est_v else None,
           "fall_reasons": fall_reasons(rows)}
    for f in factors:
        if len({r[f] for r in rows}) > 1:
            out[f"by_{f}"] = [{f: lvl, "n": len(g), "success_rate": rate(g)}
                              for lvl, g in groups(rows, f)]
    return out


__all__ = ["COLUMNS", "FALL_KINDS", "WalkSpec", "fall_reasons", "run_walk", "sample_walk_specs",
           "summarise_walks", "walk_failed", "walk_robot"]
