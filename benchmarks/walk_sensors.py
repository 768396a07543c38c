"""Walking on the robot's sensors with a wrong model: success rates and the estimator's errors,
ASLB and Bolt in MuJoCo, seeded runs (2 workers).

Usage: ``python benchmarks/walk_sensors.py [--robots aslb,bolt] [--n 10] [--cases NAME,...]
[--workers 2] [--out benchmarks/results]``. Writes ``walk_sensors.{json,md}``.

Every run walks 20 steps at 0.1 m/s forward (run k: seed k). Cases:

* ``ideal``: the engine's state (the privileged reference);
* ``sensors``: the default sensors (:mod:`aslb_coop.control.sensors`) and the base estimator;
* ``mass``: plus the controller's masses +-10 % and CoMs +-1 cm (seeded);
* ``motors``: sensors plus one tick of motor delay and joint friction (0.05 N m Coulomb,
  tanh scale 0.05 rad/s, 0.02 N m s/rad viscous), 80 % of it compensated by the controller;
* ``motors_uncompensated``: the same friction, no compensation;
* ``all``: sensors, mass, motors and the controller's mu = 0.6 on a ground whose mu is drawn
  in [0.4, 1.0] (seeded).

A run succeeds when it completes the 20 steps without a fall and its mean heading-frame
velocity is within 10 % + 5 mm/s of the command (as in ``walk_targets.py``).
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

CASES = ("ideal", "sensors", "mass", "motors", "motors_uncompensated", "all")
STEPS, SPEED = 20, 0.1


def run(robot: str, case: str, seed: int) -> dict:
    from aslb_coop.control.model_error import ModelError
    from aslb_coop.control.sensors import SensorParams
    from aslb_coop.control.walk_sweep import walk_robot
    from aslb_coop.engines.actuators import ActuatorParams

    kw: dict = {"seed": seed}
    if case != "ideal":
        kw["sensors"] = SensorParams()
    if case in ("mass", "all"):
        kw["model_error"] = ModelError(0.1, 0.01, seed)
    if case in ("motors", "motors_uncompensated", "all"):
        kw["actuators"] = ActuatorParams()
        kw["friction_compensation"] = 0.0 if case == "motors_uncompensated" else 0.8
    mu = 0.7
    if case == "all":
        kw["controller_mu"] = 0.6
        mu = float(np.random.default_rng([seed, 11]).uniform(0.4, 1.0))
    res = walk_robot(robot, "mujoco", mu, (SPEED, 0.0, 0.0), steps=STEPS, **kw)
    v = np.asarray(res.simulated_mean_velocity_heading)
    ok_v = bool(np.linalg.norm(v - [SPEED, 0.0]) <= 0.1 * SPEED + 0.005)
    done = not res.fell and res.steps_completed >= STEPS
    return {"robot": robot, "case": case, "seed": seed, "mu": mu, "steps": res.steps_completed,
            "fell": res.fell, "fall_reason": res.fall_reason, "v_heading": v.tolist(),
            "velocity_error_rms": res.velocity_error_rms, "success": done and ok_v,
            "completed": done, "estimator": res.estimator}


def _job(args):
    return run(*args)


def table(rows: list[dict]) -> str:
    head = ("| robot | case | n | 20 steps | success | v fwd mean [m/s] | est. v rms mean / max "
            "[m/s] | drift mean / max [%] |")
    lines = [head, "|" + "---|" * 8]
    keys = sorted({(r["robot"], r["case"]) for r in rows},
                  key=lambda k: (k[0], CASES.index(k[1])))
    for robot, case in keys:
        rs = [r for r in rows if r["robot"] == robot and r["case"] == case]
        est = [r["estimator"] for r in rs if r["estimator"]]
        done = [r for r in rs if r["completed"]]
        vf = np.mean([r["v_heading"][0] for r in done]) if done else float("nan")
        if est:
            vr = [e["velocity_rms"] for e in est]
            dr = [e["drift_percent"] for e in est]
            e_txt = (f"{np.mean(vr):.4f} / {np.max(vr):.4f} | "
                     f"{np.mean(dr):.2f} / {np.max(dr):.2f}")
        else:
            e_txt = "- | -"
        lines.append(f"| {robot} | {case} | {len(rs)} | {len(done)} | "
                     f"{sum(r['success'] for r in rs)} | {vf:.4f} | {e_txt} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", default="aslb,bolt")
    ap.add_argument("--n", type=int, default=10)
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="benchmarks/results")
    a = ap.parse_args(argv)
    cases = a.cases.split(",")
    bad = [c for c in cases if c not in CASES]
    if bad or a.n < 1 or not 1 <= a.workers <= 2:
        print(f"walk_sensors: cases in {', '.join(CASES)}, n >= 1, 1-2 workers", file=sys.stderr)
        return 2
    jobs = [(r, c, s) for r in a.robots.split(",") for c in cases for s in range(a.n)]
    with ProcessPoolExecutor(a.workers) as ex:
        rows = list(ex.map(_job, jobs))
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "walk_sensors.json").write_text(json.dumps(rows, indent=1))
    md = table(rows)
    (out / "walk_sensors.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
