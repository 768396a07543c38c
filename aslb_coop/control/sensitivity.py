"""Sensitivity of the closed-loop walk to the settings the paper's Sec. 10 names.

One variant changes one thing against the baseline (u_ref = 0.10 m/s forward, mu 0.7,
500 Hz, T_S 0.20 s, T_D 0.03 s, pyramid margin 0.2, symmetric legs, no noise):

* sampling period: control rate [Hz];
* phases: single-support and double-support durations T_S, T_D [s];
* friction model: mu of the engine and of the QP; the QP's pyramid margin (0: the pyramid
  inscribed in the Coulomb cone, no margin);
* leg asymmetry: the right leg's link masses and rotational inertias scaled in the ENGINE's
  model only (the controller keeps the nominal model: a model mismatch);
* sensor noise: std of the measured positions/angles [m, rad] (rates: the same number).

``run_variant(Variant) -> dict`` runs one walk; :func:`markdown` tabulates the rows.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np
import pinocchio as pin

from aslb_coop.control.closed_loop_walk import ClosedLoopConfig, walk_closed_loop
from aslb_coop.control.gait import GaitConfig
from aslb_coop.wbc.qp import WbcSettings


@dataclass(frozen=True)
class Variant:
    """One walk of the sweep: which knob (``knob``, its ``value``) and the full settings."""

    engine: str
    knob: str
    value: float
    steps: int = 8
    u_x: float = 0.10
    mu: float = 0.7
    rate: float = 500.0
    T_S: float = 0.20
    T_D: float = 0.03
    margin: float = 0.2
    right_leg_scale: float = 1.0
    noise: float = 0.0


def variants(engines: tuple[str, ...] = ("pinocchio", "mujoco"), steps: int = 8
             ) -> list[Variant]:
    """The baseline and the one-knob variants, per engine."""
    out = []
    for e in engines:
        b = Variant(e, "baseline", 0.0, steps=steps)
        out.append(b)
        out += [replace(b, knob="rate [Hz]", value=r, rate=r) for r in (250.0, 1000.0)]
        out += [replace(b, knob="T_S [s]", value=x, T_S=x) for x in (0.16, 0.24)]
        out += [replace(b, knob="T_D [s]", value=x, T_D=x) for x in (0.02, 0.05)]
        out += [replace(b, knob="mu", value=x, mu=x) for x in (0.5, 1.0)]
        out += [replace(b, knob="pyramid margin", value=x, margin=x) for x in (0.0, 0.4)]
        out += [replace(b, knob="right leg mass x", value=x, right_leg_scale=x)
                for x in (0.9, 1.1)]
        out += [replace(b, knob="noise [m, rad]", value=x, noise=x) for x in (0.0005, 0.002)]
    return out


def scale_leg(engine, leg: str, factor: float) -> None:
    """Scale the mass and rotational inertia of ``leg``'s links in the engine's model
    (Pinocchio: ``engine.sim.model.inertias``; MuJoCo: ``body_mass``, ``body_inertia``)."""
    if factor == 1.0:
        return
    if hasattr(engine, "sim"):
        m = engine.sim.model
        for j, name in enumerate(m.names):
            if name.startswith(f"{leg}_"):
                Y = m.inertias[j]
                m.inertias[j] = pin.Inertia(Y.mass * factor, Y.lever, Y.inertia * factor)
        return
    import mujoco

    m = engine.model
    for b in range(m.nbody):
        if (mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or "").startswith(f"{leg}_"):
            m.body_mass[b] *= factor
            m.body_inertia[b] *= factor
    mujoco.mj_setConst(m, engine.data)


def run_variant(v: Variant) -> dict:
    """Walk ``v`` and return its metrics (the walk's ``metrics()`` plus the variant)."""
    from aslb_coop.engines import make_engine

    engine = make_engine(v.engine, mu=v.mu)
    scale_leg(engine, "right", v.right_leg_scale)
    gait = GaitConfig(u_ref=(v.u_x, 0.0, 0.0), T_S=v.T_S, T_D=v.T_D)
    cfg = ClosedLoopConfig(steps=v.steps, gait=gait, rate=v.rate, noise=v.noise,
                           qp=WbcSettings(mu=v.mu, margin=v.margin))
    res = walk_closed_loop(cfg, engine)
    out = res.metrics()
    out.update(variant=asdict(v))
    return out


def markdown(rows: list[dict]) -> str:
    """One line per walk: engine, knob, value, steps, fall, velocity error, slip, torque."""
    lines = ["| engine | knob | value | steps | fell | v_sim x [m/s] | |v-u| [m/s] | "
             "heading [deg] | slip [mm] | max tau [N m] | QP fail |", "|" + "---|" * 11]
    for m in rows:
        v = m["variant"]
        lines.append(
            f"| {m['engine']} | {v['knob']} | {'-' if v['knob'] == 'baseline' else v['value']} "
            f"| {m['steps_completed']}/{v['steps']} | {'yes' if m['fell'] else 'no'} | "
            f"{m['simulated_mean_velocity_world'][0]:.3f} | {m['velocity_error_m_s']:.3f} | "
            f"{m['heading_drift_deg']:.1f} | {1e3 * m['max_foot_slip_m']:.1f} | "
            f"{m['max_torque_nm']:.1f} | {m['qp_failures']} |")
    return "\n".join(lines) + "\n"


def finite(x: float) -> float | None:
    """JSON-safe float (NaN/inf -> None)."""
    return float(x) if np.isfinite(x) else None


__all__ = ["Variant", "variants", "scale_leg", "run_variant", "markdown", "finite"]
