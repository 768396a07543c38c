"""Coupled forward dynamics (the core's QP, :mod:`aslb_coop.core.coupled`) vs ``pinocchio.aba``.

For each robot and each method of :data:`aslb_coop.core.coupled.METHODS` (ProxSuite sparse,
ProxSuite dense, direct sparse KKT by ``scipy.sparse.linalg.splu``, dense KKT), over random states
``(q, v, tau)``: the median time of a whole ``CoupledSolver.solve`` (assembly of the agents' M_i,
h_i and consensus rows + solve) [us], of the solver call alone (``solve_ms``) [us], and the
accuracy ``max |a_coop - a_aba|`` [rad/s^2, m/s^2]. ``aba_us`` is ``pinocchio.aba`` on the lumped
model (median over ``calls`` calls).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from aslb_coop.bench.timing import time_calls


def coupled_entry(model, repeats: int, calls: int, seed: int = 0) -> dict[str, Any]:
    """Timings and accuracy of every coupled-dynamics method on one lumped model."""
    import pinocchio as pin

    from aslb_coop.core.certificate import TOLERANCE, finite_limits
    from aslb_coop.core.coupled import METHODS, CoupledSolver
    from aslb_coop.core.distributed import DistributedSolver
    from aslb_coop.core.split import split_model

    rng = np.random.default_rng(seed)
    split = split_model(model)
    data = model.createData()
    states = []
    # the certificate's states (``aslb-coop check``): configurations within the joint limits;
    # unbounded angles reach ill-conditioned postures where even the dense KKT solve loses
    # ~1e-8 [m/s^2] against ABA (g1)
    pin.seed(int(seed))
    lo, hi = finite_limits(model)
    for _ in range(max(1, repeats)):
        q = pin.randomConfiguration(model, lo, hi)
        states.append((q, rng.normal(size=model.nv), rng.normal(size=model.nv)))
    ref = [pin.aba(model, data, q, v, tau).copy() for q, v, tau in states]
    q0, v0, t0 = states[0]
    out: dict[str, Any] = {
        "lumped_nv": int(model.nv),
        "agents_nv": [int(a.nv) for a in split.agents],
        "n_constraints": 6 * len(split.cuts),
        "aba_us": time_calls(pin.aba, (model, data, q0, v0, t0), n=calls).median_us,
        "states": len(states),
        "max_abs_accel": float(max(np.max(np.abs(a), initial=0.0) for a in ref)),
        "tolerance": TOLERANCE,  # the certificate's [m/s^2, rad/s^2]
        "methods": {},
    }
    for method in (*METHODS, "distributed"):
        solver = (DistributedSolver(split) if method == "distributed"
                  else CoupledSolver(split, method))
        solver.solve(*states[0])  # warm-up (first call builds the QP)
        total, solve, err = [], [], 0.0
        for (q, v, tau), a_ref in zip(states, ref, strict=True):
            t = time.perf_counter()
            res = solver.solve(q, v, tau)
            total.append(1e6 * (time.perf_counter() - t))
            solve.append(1e3 * res.solve_ms)
            err = max(err, float(np.max(np.abs(res.a - a_ref))))
        out["methods"][method] = {
            "total_us": float(np.median(total)),
            "solve_us": float(np.median(solve)),
            "max_accel_error": err,
            "within_tolerance": bool(err <= TOLERANCE),
            "status": res.status,
        }
    out["kkt_breakdown"] = kkt_breakdown(CoupledSolver(split, "kkt_sparse"), states[0], calls)
    return out


def kkt_breakdown(solver, state, calls: int) -> dict[str, float]:
    """Linear algebra only, on the KKT system of one state [us]: ``sp.bmat`` assembly of
    ``[[H, A^T], [A, 0]]``, ``splu`` factor + solve, ``spsolve``, dense ``numpy.linalg.solve``."""
    import scipy.sparse as sp
    from scipy.sparse.linalg import splu, spsolve

    H, g, A, b, _ = solver.assemble(*state)
    rhs = np.concatenate([-g, b])
    build = lambda: sp.bmat([[H, A.T], [A, None]], format="csc")  # noqa: E731
    kkt = build()
    dense = kkt.toarray()
    n = max(100, calls // 10)
    return {
        "size": int(kkt.shape[0]),
        "nnz": int(kkt.nnz),
        "bmat_us": time_calls(build, n=n).median_us,
        "splu_solve_us": time_calls(lambda: splu(kkt).solve(rhs), n=n).median_us,
        "spsolve_us": time_calls(lambda: spsolve(kkt, rhs), n=n).median_us,
        "dense_solve_us": time_calls(np.linalg.solve, (dense, rhs), n=n).median_us,
    }


def run(cfg) -> dict[str, Any]:
    """Coupled-dynamics section over ``cfg.robots`` (robots that fail are reported unavailable)."""
    from aslb_coop.bench.runner import guarded
    from aslb_coop.robots.loading import load_model

    out: dict[str, Any] = {}
    for name in cfg.robots:
        out[name] = guarded(lambda n=name: coupled_entry(load_model(n), cfg.qp_repeats,
                                                         cfg.calls, cfg.seed))
    return out
