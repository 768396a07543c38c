"""Numeric EoM cost, lumped vs distributed: Pinocchio's M, C, G and h, lumped and per agent.

Timed functions (each at one random state, ``n`` calls, median [us]): ``crba`` (M),
``computeCoriolisMatrix`` (C), ``computeGeneralizedGravity`` (G), and ``nonLinearEffects``
(h = C v + G). The *EoM cost* of a model is ``crba + computeCoriolisMatrix +
computeGeneralizedGravity`` (everything the agent's dynamics (28) need). Over the agents:
``sum`` is the sequential cost, ``max`` the critical path when agents run in parallel.
``*_net_us`` subtract each function's dispatch overhead (the same call on an empty model).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aslb_coop.bench.cases import BenchCase, ModelCase
from aslb_coop.bench.timing import Timing, net, time_calls

FUNCTIONS = ("crba", "computeCoriolisMatrix", "computeGeneralizedGravity", "nonLinearEffects")
EOM_PARTS = FUNCTIONS[:3]


def random_state(model, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A random configuration (neutral integrated by a unit-normal step) and velocity."""
    import pinocchio as pin

    q = pin.integrate(model, pin.neutral(model), rng.standard_normal(model.nv))
    return q, rng.standard_normal(model.nv)


def _args(fn: str, model, data, q: np.ndarray, v: np.ndarray) -> tuple:
    if fn in ("crba", "computeGeneralizedGravity"):
        return (model, data, q)
    return (model, data, q, v)


def time_model(model, n: int, rng: np.random.Generator) -> dict[str, Timing]:
    """Median time of each function in :data:`FUNCTIONS` on ``model``."""
    import pinocchio as pin

    data = model.createData()
    q, v = random_state(model, rng)
    return {fn: time_calls(getattr(pin, fn), _args(fn, model, data, q, v), n=n) for fn in FUNCTIONS}


def dispatch_overhead(n: int) -> dict[str, Timing]:
    """Each function of :data:`FUNCTIONS` on an empty model (nq = nv = 0): the call's fixed cost."""
    import pinocchio as pin

    model = pin.Model()
    data = model.createData()
    z = np.zeros(0)
    return {fn: time_calls(getattr(pin, fn), _args(fn, model, data, z, z), n=n)
            for fn in FUNCTIONS}


def _model_row(mc: ModelCase, t: dict[str, Timing], disp: dict[str, Timing]) -> dict[str, Any]:
    row: dict[str, Any] = {"name": mc.name, "nq": int(mc.model.nq), "nv": int(mc.model.nv),
                           "nbodies": int(mc.model.nbodies)}
    for fn in FUNCTIONS:
        row[f"{fn}_us"] = t[fn].median_us
        row[f"{fn}_net_us"] = net(t[fn], disp[fn])
    row["eom_us"] = sum(t[fn].median_us for fn in EOM_PARTS)
    row["eom_net_us"] = sum(net(t[fn], disp[fn]) for fn in EOM_PARTS)
    return row


def eom_cost(case: BenchCase, n: int = 1000, seed: int = 0,
             disp: dict[str, Timing] | None = None) -> dict[str, Any]:
    """Lumped vs per-agent timings; totals ``lumped_us``, ``agents_sum_us``, ``agents_max_us``."""
    rng = np.random.default_rng(seed)
    if disp is None:
        disp = dispatch_overhead(n)
    lumped = _model_row(case.lumped, time_model(case.lumped.model, n, rng), disp)
    agents = [_model_row(a, time_model(a.model, n, rng), disp) for a in case.agents]
    out: dict[str, Any] = {
        "lumped_nv": lumped["nv"],
        "agents_nv": [a["nv"] for a in agents],
        "lumped": lumped,
        "agents": agents,
        "calls": n,
        "lumped_us": lumped["eom_us"],
        "agents_sum_us": sum(a["eom_us"] for a in agents),
        "agents_max_us": max(a["eom_us"] for a in agents),
        "lumped_net_us": lumped["eom_net_us"],
        "agents_sum_net_us": sum(a["eom_net_us"] for a in agents),
        "agents_max_net_us": max(a["eom_net_us"] for a in agents),
        "per_function": {},
    }
    for fn in FUNCTIONS:
        out["per_function"][fn] = {
            "lumped_us": lumped[f"{fn}_us"],
            "agents_sum_us": sum(a[f"{fn}_us"] for a in agents),
            "agents_max_us": max(a[f"{fn}_us"] for a in agents),
            "lumped_net_us": lumped[f"{fn}_net_us"],
            "agents_sum_net_us": sum(a[f"{fn}_net_us"] for a in agents),
            "agents_max_net_us": max(a[f"{fn}_net_us"] for a in agents),
        }
    return out
