"""Monte Carlo of the rest check alone (``uav_ugv.landing.resting.rest_verdict``): landings
scattered around the pad centre, white relative fixes, the verdict of each rule.

Per landing: P(kept and inside the tolerance), P(kept and outside), the mean time to the
verdict [s] and docked landings per second of a landing cycle (the verdict time plus
``--cycle`` s for the settle, lift-off, hover and descent).  Usage:

    python scripts/rest_check_mc.py [--rule before|k2|current] [--n 4000] [--landing 0.0143]
                                    [--fix 0.0707] [--seed 0] [--json]

``--landing``: std per axis of where the quad lands [m]; 1.43 cm at 5 cm fixes: the Rayleigh
law with P(r <= 2 cm) = 62.5 %, the share of landings inside 2 cm at 5 cm noise without the
rest check (docs/robustness.md).  ``--fix``: std per axis of one relative fix [m] (5 cm on
both agents: 7.07 cm).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace

import numpy as np

from uav_ugv.control.governor import GovernorConfig
from uav_ugv.landing.final_approach import LandingConfig
from uav_ugv.landing.resting import RestEstimate, rest_verdict

DT = GovernorConfig().lmpc.dt  # [s] one fix per control period


def running_mean(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Running mean (n, 2) and std of the mean (n,) (larger axis) of fixes ``e`` (n, 2): what
    ``uav_ugv.landing.resting.rest_estimate`` gives on every prefix, vectorised."""
    k = np.arange(1, e.shape[0] + 1)[:, None]
    mean = np.cumsum(e, axis=0) / k
    var = (np.cumsum(e * e, axis=0) - k * mean * mean) / np.maximum(k - 1, 1)
    return mean, np.sqrt(np.maximum(var, 0.0).max(axis=1) / k[:, 0])


def verdict(mean: np.ndarray, sem: np.ndarray, cfg: LandingConfig,
            sequential: bool) -> tuple[str, int]:
    """The verdict and the fixes it took: every step from ``rest_min_fixes`` on
    (``sequential``), or once at the end of the window."""
    n_end = int(round(cfg.rest_check / DT)) + 1
    looks = range(cfg.rest_min_fixes, n_end + 1) if sequential else [n_end]
    for n in looks:
        v = rest_verdict(RestEstimate(mean[n - 1], float(sem[n - 1]), n), cfg, n == n_end)
        if v is not None:
            return v, n
    raise AssertionError("the last look always gives a verdict")


def rules() -> dict[str, tuple[LandingConfig, bool]]:
    """The rules compared: name -> (config, sequential)."""
    cur = LandingConfig()
    return {"before": (replace(cur, rest_check=2.0, k_rest=1.0), False),  # one look at 2 s
            "k2": (replace(cur, rest_check=6.0, k_rest=2.0), True),  # sequential, 2 std
            "current": (cur, True)}


def evaluate(cfg: LandingConfig, sequential: bool, n: int, landing: float, fix: float,
             cycle: float, seed: int) -> dict:
    """The rule on ``n`` landings (the same landings and fixes for every rule of a seed)."""
    rng = np.random.default_rng(seed)
    n_max = int(round(cfg.rest_check / DT)) + 1
    ok = bad = 0
    t_sum = 0.0
    for _ in range(n):
        r = rng.normal(0.0, landing, 2)
        mean, sem = running_mean(r + rng.normal(0.0, fix, (n_max, 2)))
        v, k = verdict(mean, sem, cfg, sequential)
        t_sum += (k - 1) * DT  # the first fix is stamped at the start of the window
        if v == "keep":
            inside = float(np.linalg.norm(r)) <= cfg.dock_tol
            ok, bad = ok + inside, bad + (not inside)
    t_dec = t_sum / n
    return {"kept_inside": ok / n, "kept_outside": bad / n,
            "outside_of_kept": bad / max(ok + bad, 1), "verdict_s": t_dec,
            "docked_per_cycle_s": ok / n / (t_dec + cycle)}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rule", choices=list(rules()), action="append",
                    help="rule(s) to evaluate (default all)")
    ap.add_argument("--n", type=int, default=4000, help="landings per rule")
    ap.add_argument("--landing", type=float, default=0.0143, help="landing std per axis [m]")
    ap.add_argument("--fix", type=float, default=0.0707, help="relative fix std per axis [m]")
    ap.add_argument("--cycle", type=float, default=4.0, help="[s] a landing cycle besides "
                    "the verdict time")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true",
                    help="print one JSON object (the rules' metrics under 'rules')")
    a = ap.parse_args(argv)
    if a.n < 1 or not (a.landing >= 0 and a.fix > 0 and a.cycle >= 0):
        print("rest_check_mc: --n must be >= 1, --landing >= 0, --fix > 0 and --cycle >= 0",
              file=sys.stderr)
        raise SystemExit(2)
    out = {name: evaluate(cfg, seq, a.n, a.landing, a.fix, a.cycle, a.seed)
           for name, (cfg, seq) in rules().items() if name in (a.rule or rules())}
    if a.json:
        print(json.dumps({"landing_std_m": a.landing, "fix_std_m": a.fix, "n": a.n,
                          "rules": [{"rule": k, **m} for k, m in out.items()]}))
        return
    print(f"landing std {a.landing * 100:.2f} cm per axis, fix std {a.fix * 100:.2f} cm, "
          f"n = {a.n}")
    for name, m in out.items():
        print(f"{name}: kept inside {m['kept_inside']:.3f}, kept outside "
              f"{m['kept_outside']:.4f} ({m['outside_of_kept']:.1%} of the kept), verdict "
              f"after {m['verdict_s']:.2f} s, docked per cycle second "
              f"{m['docked_per_cycle_s']:.4f}")


if __name__ == "__main__":
    main()
