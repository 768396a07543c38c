"""The coupled forward dynamics API on a split robot, checked against ``pinocchio.aba``.

Shows: ``aslb_coop.load_model`` + ``aslb_coop.split_model``, then both ways to solve the
cooperative QP of the agents (paper Sec. 4.3-4.5): the one-call
``aslb_coop.coupled_forward_dynamics(split, q, v, tau)`` (solver cached on the split) and an
explicit ``aslb_coop.CoupledSolver(split, method)`` (one per method).  Each result carries the
lumped accelerations ``a``, the per-agent accelerations and the interface wrenches of the cuts.

Run::

    python examples/coupled_dynamics.py [ROBOT_OR_URDF] [STATES]     # default: bolt, 5 states
"""

from __future__ import annotations

import sys
import warnings

import numpy as np
import pinocchio as pin

import aslb_coop


def main(argv: list[str]) -> int:
    robot = argv[0] if argv else "bolt"
    n = int(argv[1]) if len(argv) > 1 else 5
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # missing meshes: dynamics need no geometry
        model = aslb_coop.load_model(robot)
    split = aslb_coop.split_model(model)
    print(f"{robot}: nv={model.nv}, agents {[a.name for a in split.agents]}, "
          f"cuts {[c.joint for c in split.cuts]}")
    dense = aslb_coop.CoupledSolver(split, method="kkt_dense")
    data = model.createData()
    rng = np.random.default_rng(0)
    worst = 0.0
    for k in range(n):
        q = pin.randomConfiguration(model, -np.pi * np.ones(model.nq), np.pi * np.ones(model.nq))
        v, tau = rng.normal(size=model.nv), rng.normal(size=model.nv)
        a_ref = pin.aba(model, data, q, v, tau)
        res = aslb_coop.coupled_forward_dynamics(split, q, v, tau)   # proxqp_sparse
        res_dense = dense.solve(q, v, tau)
        err = max(np.abs(res.a - a_ref).max(), np.abs(res_dense.a - a_ref).max())
        worst = max(worst, float(err))
        w = res.wrenches[0]
        print(f"state {k}: |a - aba| = {err:.1e}, QP {res.solve_ms:.2f} ms ({res.status}), "
              f"consensus residual {res.consensus_residual:.1e}, first cut force "
              f"[{w[0]:+.2f} {w[1]:+.2f} {w[2]:+.2f}] N")
    ok = worst < 1e-8
    print(f"max |coupled - pinocchio.aba| = {worst:.2e} over {n} states: "
          f"{'OK' if ok else 'FAILED'} (< 1e-8)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
