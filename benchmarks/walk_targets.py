"""Closed-loop walking targets in both engines, for the ASLB and Bolt: one process per case
(2 workers).

Usage: ``python benchmarks/walk_targets.py [--robots aslb,bolt] [--out DIR]
[--engines pinocchio,mujoco] [--cases NAME,...] [--workers 2]``. Writes
``walk_targets.{json,md}`` (the ASLB) and ``walk_targets_bolt.{json,md}``.

Bolt's cases: the velocity commands (forward 0 to 0.3 m/s, backward 0.1, lateral
+-0.1, in place, turning +-0.4 rad/s at 0.1 m/s and in place) and pushes of 0.25 N s per kg
(0.1 s at the base, forward and lateral) starting at six phases of the gait cycle.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

#: name -> (u_ref F_I [m/s], mu, pushes "FX,FY,FZ@T+D", noise [m, rad])
CASES: dict[str, tuple[tuple[float, float, float], float, tuple[str, ...], float]] = {
    "fwd_0.05": ((0.05, 0.0, 0.0), 0.7, (), 0.0),
    "fwd_0.10": ((0.10, 0.0, 0.0), 0.7, (), 0.0),
    "fwd_0.15": ((0.15, 0.0, 0.0), 0.7, (), 0.0),
    "diag_+0.03": ((0.10, 0.0, 0.03), 0.7, (), 0.0),
    "diag_-0.03": ((0.10, 0.0, -0.03), 0.7, (), 0.0),
    "mu_0.4": ((0.10, 0.0, 0.0), 0.4, (), 0.0),
    "push_lateral_8N": ((0.10, 0.0, 0.0), 0.7, ("0,8,0@2.18+0.1",), 0.0),
    "push_forward_5N": ((0.10, 0.0, 0.0), 0.7, ("5,0,0@2.18+0.1",), 0.0),
    "noise_1mm": ((0.10, 0.0, 0.0), 0.7, (), 0.001),
    "turn_+0.4": ((0.10, 0.0, 0.0), 0.7, (), 0.0),
    "turn_-0.4": ((0.10, 0.0, 0.0), 0.7, (), 0.0),
}
#: yaw rate [rad/s] of the turning cases
YAW_RATE: dict[str, float] = {"turn_+0.4": 0.4, "turn_-0.4": -0.4}
#: angle noise [rad] where it differs from the position noise (the issue's 1 mm / 0.01 rad)
NOISE_ANGLE: dict[str, float] = {"noise_1mm": 0.01}
STEPS = 20

#: Bolt: name -> ((forward, left) [m/s], yaw rate [rad/s], push (direction, phase k of 6) or None)
BOLT_CASES: dict[str, tuple[tuple[float, float], float, tuple[str, int] | None]] = {
    "stand_in_place": ((0.0, 0.0), 0.0, None),
    "fwd_0.10": ((0.10, 0.0), 0.0, None),
    "fwd_0.20": ((0.20, 0.0), 0.0, None),
    "fwd_0.30": ((0.30, 0.0), 0.0, None),
    "back_0.10": ((-0.10, 0.0), 0.0, None),
    "left_0.10": ((0.0, 0.10), 0.0, None),
    "right_0.10": ((0.0, -0.10), 0.0, None),
    "turn_left_0.4": ((0.10, 0.0), 0.4, None),
    "turn_right_0.4": ((0.10, 0.0), -0.4, None),
    "spin_left_0.4": ((0.0, 0.0), 0.4, None),
    "spin_right_0.4": ((0.0, 0.0), -0.4, None),
    **{f"push_{d}_{k}": ((0.10, 0.0), 0.0, (d, k)) for d in ("forward", "lateral")
       for k in range(6)},
}
#: push impulse per kg [N s / kg] (the ASLB's 8 N x 0.1 s over its mass), its duration [s] and
#: the first phase's start [s]
PUSH_PER_KG, PUSH_S, PUSH_T0 = 0.25, 0.1, 2.5
#: Bolt's foot width [m]: its collision sphere is cut flat at y = +-8.25 mm
FOOT_WIDTH = 0.0165


def run_case(engine: str, name: str) -> dict:
    from aslb_coop.control import ClosedLoopConfig, GaitConfig, parse_push, walk_closed_loop
    from aslb_coop.engines import make_engine

    u, mu, pushes, noise = CASES[name]
    cfg = ClosedLoopConfig(steps=STEPS, gait=GaitConfig(u_ref=u, yaw_rate=YAW_RATE.get(name, 0.0)),
                           noise=noise,
                           noise_angle=NOISE_ANGLE.get(name),
                           pushes=tuple(parse_push(p) for p in pushes))
    t0 = time.perf_counter()
    res = walk_closed_loop(cfg, make_engine(engine, mu=mu))
    out = res.metrics()
    out.update(case=name, wall_s=time.perf_counter() - t0, mu=mu, pushes=list(pushes),
               noise=noise, noise_angle=NOISE_ANGLE.get(name, noise))
    return out


def run_bolt_case(engine: str, name: str, push_per_kg: float = PUSH_PER_KG) -> dict:
    from aslb_coop.control import ClosedLoopConfig, parse_push, walk_closed_loop
    from aslb_coop.control.split_walk_robot import SplitWalkRobot, biped_gait
    from aslb_coop.engines import make_engine

    (vx, vy), w, push = BOLT_CASES[name]
    robot = SplitWalkRobot("bolt")
    gait = biped_gait(robot, u_ref=(vx, 0.0, -vy), yaw_rate=w)
    pushes: tuple[str, ...] = ()
    if push is not None:
        f = push_per_kg * robot.mass() / PUSH_S
        t0 = PUSH_T0 + push[1] * 2.0 * (gait.T_S + gait.T_D) / 6.0
        vec = f"{f:.4f},0,0" if push[0] == "forward" else f"0,{f:.4f},0"
        pushes = (f"{vec}@{t0:.4f}+{PUSH_S}",)
    cfg = ClosedLoopConfig(steps=STEPS, gait=gait, pushes=tuple(parse_push(p) for p in pushes))
    t0 = time.perf_counter()
    res = walk_closed_loop(cfg, make_engine(engine, robot="bolt"), robot)
    out = res.metrics()
    out.update(case=name, wall_s=time.perf_counter() - t0, command=[vx, vy, w],
               pushes=list(pushes), push_per_kg=push_per_kg if push else 0.0)
    return out


def bolt_verdict(m: dict) -> dict[str, bool]:
    """Bolt's targets: 20 steps without a fall; without a push, the heading-frame velocity
    within 10 % + 5 mm/s and the yaw rate within 10 % + 0.02 rad/s of the command; the feet's
    centres at least a foot's width apart laterally (neither crossing nor touching); |tau|
    within the ODRI peak; no QP failure; QP median <= 1 ms; slip <= 2 mm per stance in the
    Pinocchio engine."""
    vx, vy, w = m["command"]
    v = np.asarray(m["simulated_mean_velocity_heading"])
    u = np.array([vx, vy])
    ok = {"no_fall": not m["fell"] and m["steps_completed"] >= STEPS}
    if not m["pushes"]:  # a push recovery is judged on the walk it completes, not its speed
        ok["velocity"] = bool(np.linalg.norm(v - u) <= 0.1 * np.linalg.norm(u) + 0.005)
        ok["yaw_rate"] = abs(m["simulated_mean_yaw_rate"] - w) <= 0.1 * abs(w) + 0.02
    ok |= {"separation": m["min_foot_separation_m"] >= FOOT_WIDTH,
          "torque": m["max_torque_nm"] <= max(m["torque_limit_nm"]) + 1e-6,
          "qp_failures": m["qp_failures"] == 0,
          "qp_median": m["control_qp_ms"]["median"] <= 1.0}
    if m["engine"] == "pinocchio":
        ok["slip"] = m["max_foot_slip_m"] <= 0.002
    return ok


def bolt_markdown(rows: list[dict]) -> str:
    head = ("| engine | case | steps | v heading [m/s] | yaw rate [rad/s] | push [N s/kg] | "
            "slip [mm] | sep [cm] | tau [N m] | QP fail | QP ms med | missed |")
    lines = [head, "|" + "---|" * 12]
    for m in rows:
        v = m["simulated_mean_velocity_heading"]
        missed = [k for k, ok in bolt_verdict(m).items() if not ok]
        lines.append(
            f"| {m['engine']} | {m['case']} | {m['steps_completed']} | "
            f"({v[0]:.3f}, {v[1]:.3f}) | {m['simulated_mean_yaw_rate']:.3f} | "
            f"{m['push_per_kg']:.2f} | {1e3 * m['max_foot_slip_m']:.1f} | "
            f"{1e2 * m['min_foot_separation_m']:.1f} | {m['max_torque_nm']:.2f} | "
            f"{m['qp_failures']} | {m['control_qp_ms']['median']:.2f} | "
            f"{', '.join(missed) or '-'} |")
    return "\n".join(lines) + "\n"


def verdict(m: dict) -> dict[str, bool]:
    """Which targets a run meets (see the table in docs/simulation.md)."""
    u = np.asarray(m["u_ref"])
    v = np.asarray(m["simulated_mean_velocity_world"])
    w = float(m.get("yaw_rate_ref", 0.0))
    if w != 0.0:  # turning: the velocity in the turning heading frame, and the yaw rate
        u, v = np.array([u[0], -u[2]]), np.asarray(m["simulated_mean_velocity_heading"])
    ok = {"no_fall": not m["fell"] and m["steps_completed"] >= STEPS,
          "velocity": bool(np.linalg.norm(v - u) <= 0.1 * np.linalg.norm(u) + 0.005),
          "separation": m["min_foot_separation_m"] >= 0.04,
          "torque": m["max_torque_nm"] <= 12.0 + 1e-6,
          "qp_failures": m["qp_failures"] == 0}
    if m["engine"] == "pinocchio":
        ok["slip"] = m["max_foot_slip_m"] <= 0.002
    if w != 0.0:
        ok["yaw_rate"] = abs(m["simulated_mean_yaw_rate"] - w) <= 0.1 * abs(w) + 0.02
    elif abs(u[2]) < 1e-12:
        ok["heading"] = m["heading_drift_deg"] <= 10.0
        ok["lateral"] = m["lateral_drift_m"] <= 0.05
    return ok


def markdown(rows: list[dict]) -> str:
    head = ("| engine | case | steps | fell | v_sim [m/s] | |v-u| [m/s] | heading [deg] | "
            "lateral [m] | slip [mm] | sep [cm] | tau [N m] | QP fail | QP ms med/p99 | "
            "wall [s] | missed |")
    lines = [head, "|" + "---|" * 15]
    for m in rows:
        v = m["simulated_mean_velocity_world"]
        case = m["case"]
        if m.get("yaw_rate_ref", 0.0):  # turning: heading-frame velocity in F_I's components
            vh = m["simulated_mean_velocity_heading"]
            v = [vh[0], v[1], -vh[1]]
            case += f" (yaw rate {m['simulated_mean_yaw_rate']:.3f} rad/s)"
        err = float(np.linalg.norm(np.asarray(v) - np.asarray(m["u_ref"])))
        missed = [k for k, ok in verdict(m).items() if not ok]
        lines.append(
            f"| {m['engine']} | {case} | {m['steps_completed']} | {m['fell']} | "
            f"({v[0]:.3f}, {v[1]:.3f}, {v[2]:.3f}) | {err:.4f} | {m['heading_drift_deg']:.1f} | "
            f"{m['lateral_drift_m']:.3f} | {1e3 * m['max_foot_slip_m']:.1f} | "
            f"{1e2 * m['min_foot_separation_m']:.1f} | {m['max_torque_nm']:.1f} | "
            f"{m['qp_failures']} | {m['control_qp_ms']['median']:.2f}/"
            f"{m['control_qp_ms']['p99']:.2f} | {m['wall_s']:.1f} | "
            f"{', '.join(missed) or '-'} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", default="aslb,bolt")
    ap.add_argument("--out", default="benchmarks/results")
    ap.add_argument("--engines", default="pinocchio,mujoco")
    ap.add_argument("--cases", default=None, help="case names (default: every case)")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    engines = [e for e in a.engines.split(",") if e]
    robots = [r for r in a.robots.split(",") if r]
    table = {"aslb": (CASES, run_case, markdown, "walk_targets"),
             "bolt": (BOLT_CASES, run_bolt_case, bolt_markdown, "walk_targets_bolt")}
    if any(r not in table for r in robots):
        print(f"unknown robot in '{a.robots}' (choose aslb, bolt)", file=sys.stderr)
        return 2
    out = Path(a.out)
    for robot in robots:
        known, run, md, stem = table[robot]
        cases = [c for c in (a.cases or ",".join(known)).split(",") if c in known]
        if a.cases and not cases:
            continue
        bad = [c for c in (a.cases.split(",") if a.cases else []) if c not in CASES
               and c not in BOLT_CASES]
        if bad:
            print(f"unknown case(s) {', '.join(bad)}", file=sys.stderr)
            return 2
        jobs = [(e, c) for e in engines for c in cases]
        with ProcessPoolExecutor(max_workers=max(1, min(a.workers, 2))) as pool:
            rows = list(pool.map(run, *zip(*jobs, strict=True)))
        out.mkdir(parents=True, exist_ok=True)
        (out / f"{stem}.json").write_text(json.dumps(rows, indent=2))
        (out / f"{stem}.md").write_text(md(rows))
        print(md(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
