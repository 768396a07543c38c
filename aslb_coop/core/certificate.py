"""Certificate that a split's coupled agents reproduce the lumped dynamics (ABA and RNEA).

For ``samples`` random states (q from ``pin.randomConfiguration`` within finite limits, seeded
with ``pin.seed(seed)``; v, tau standard normal from ``numpy`` with ``seed``) the coupled QP of
:mod:`aslb_coop.core.coupled` is solved and compared with ``pinocchio.aba`` (accelerations) and with
the lumped RNEA joint wrenches moved to each cut's interface frame (interface wrenches).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aslb_coop.errors import InputError

TOLERANCE = 1e-8


@dataclass
class Certificate:
    """Outcome of :func:`certify` (errors are absolute max-norms [m/s^2, rad/s^2] / [N, N m])."""

    robot: str
    max_accel_error: float
    max_wrench_error: float
    lumped_nv: int
    agents: list[dict[str, Any]]
    passed: bool
    samples: int = 0
    seed: int = 0
    cuts: list[str] = field(default_factory=list)
    method: str = "proxqp_sparse"
    tolerance: float = TOLERANCE
    max_consensus_residual: float = 0.0
    median_solve_ms: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def finite_limits(model, span: float = np.pi) -> tuple[np.ndarray, np.ndarray]:
    """Position limits with infinite (or huge) entries replaced by +-``span``."""
    lo = np.asarray(model.lowerPositionLimit, dtype=float).copy()
    hi = np.asarray(model.upperPositionLimit, dtype=float).copy()
    with np.errstate(over="ignore", invalid="ignore"):
        bad = ~np.isfinite(lo) | ~np.isfinite(hi) | (hi - lo > 2 * span) | (hi < lo)
    lo[bad], hi[bad] = -span, span
    return lo, hi


def interface_wrenches(model, q, v, a, fext=None) -> dict[int, np.ndarray]:
    """Parent-on-child wrench of every lumped joint, in its interface frame (lumped RNEA)."""
    import pinocchio as pin

    d = model.createData()
    if fext is None:
        pin.rnea(model, d, q, v, a)
    else:
        pin.rnea(model, d, q, v, a, fext)
    return {j: (model.jointPlacements[j].inverse() * d.liMi[j]).act(d.f[j]).vector
            for j in range(1, model.njoints)}


def certificate_loop(check: Callable[[], tuple[float, float, float, float]], samples: int,
                     seed: int, tol: float, **fields: Any) -> Certificate:
    """Run ``check()`` (one random sample -> accel error, wrench error, consensus residual,
    solve ms) ``samples`` times; the certificate of the maxima (``fields``: robot, agents, ...)."""
    e_acc = e_w = e_c = 0.0
    times = []
    for _ in range(int(samples)):
        acc, wrench, consensus, ms = check()
        e_acc, e_w, e_c = max(e_acc, acc), max(e_w, wrench), max(e_c, consensus)
        times.append(ms)
    ok = bool(np.isfinite(e_acc) and np.isfinite(e_w) and e_acc <= tol and e_w <= tol)
    return Certificate(max_accel_error=e_acc, max_wrench_error=e_w, passed=ok,
                       samples=int(samples), seed=int(seed), tolerance=tol,
                       max_consensus_residual=e_c, median_solve_ms=float(np.median(times)),
                       **fields)


def certify(model_or_name, cuts: list[str] | None = None, fixed_base: bool | None = None,
            samples: int = 20, seed: int = 0, method: str = "proxqp_sparse",
            tol: float = TOLERANCE) -> Certificate:
    """Split ``model_or_name`` (pin.Model, robot name or URDF path) and certify the coupled QP."""
    import pinocchio as pin

    from aslb_coop.core.coupled import CoupledSolver
    from aslb_coop.core.distributed import DistributedSolver
    from aslb_coop.core.split import massless_subtrees, split_model
    from aslb_coop.robots.loading import load_robot

    if int(samples) < 1:
        raise InputError(f"--samples must be >= 1, got {samples}")
    if isinstance(model_or_name, pin.Model):
        model, name = model_or_name, model_or_name.name
    else:
        r = load_robot(model_or_name, fixed_base)
        model, name = r.model, r.name if not isinstance(model_or_name, Path) else r.path.stem
    if model.nv == 0:
        raise InputError(f"{name}: no degree of freedom, nothing to certify")
    light = massless_subtrees(model)
    if light:
        more = f" and {len(light) - 3} more" if len(light) > 3 else ""
        raise InputError(f"{name}: singular mass matrix, joints {', '.join(light[:3])}{more} move "
                         "massless subtrees (forward dynamics undefined)")
    split = split_model(model, cuts)
    solver = DistributedSolver(split) if method == "distributed" else CoupledSolver(split, method)
    rng = np.random.default_rng(seed)
    pin.seed(int(seed))  # randomConfiguration draws from Pinocchio's own generator
    lo, hi = finite_limits(model)
    data = model.createData()
    def check() -> tuple[float, float, float, float]:
        q = pin.randomConfiguration(model, lo, hi)
        v = rng.normal(size=model.nv)
        tau = rng.normal(size=model.nv)
        a_ref = pin.aba(model, data, q, v, tau)
        res = solver.solve(q, v, tau)
        w_ref = interface_wrenches(model, q, v, a_ref)
        e_w = 0.0
        for c, w in zip(split.cuts, res.wrenches, strict=True):
            e_w = max(e_w, float(np.max(np.abs(w - w_ref[c.lumped_joint]))))
        return (float(np.max(np.abs(res.a - a_ref), initial=0.0)), e_w, res.consensus_residual,
                res.solve_ms)

    return certificate_loop(
        check, samples, seed, tol, robot=str(name), lumped_nv=model.nv,
        agents=[{"name": a.name, "nq": a.nq, "nv": a.nv} for a in split.agents],
        cuts=[c.joint for c in split.cuts], method=method)
