"""The ``native`` bench section: its compiled EoM equals Pinocchio's, its plan and crossover
are what they say; no wall-clock asserts (speed numbers live in ``aslb-coop bench``)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aslb_coop.bench.native import core_plan, crossover, distributed_entry, eom_entry
from aslb_coop.core.split import split_model
from aslb_coop.robots.loading import load_model
from coop_common.native import extension


def test_compiled_eom_terms_equal_pinocchio():
    split = split_model(load_model("talos"))
    models = [split.model] + [a.model for a in split.agents]
    eom = extension().EomNative([m.saveToString() for m in models], 2)
    rng = np.random.default_rng(2)
    for k, m in enumerate(models):
        d = m.createData()
        q = pin.integrate(m, pin.neutral(m), rng.normal(size=m.nv))
        v = rng.normal(size=m.nv)
        eom.set_state(k, q, v)
        mm, c, g = eom.terms(k)
        ref = pin.crba(m, d, q)
        np.testing.assert_allclose(mm, np.triu(ref) + np.triu(ref, 1).T, atol=1e-12)
        np.testing.assert_allclose(c, pin.computeCoriolisMatrix(m, d, q, v), atol=1e-12)
        np.testing.assert_allclose(g.ravel(), pin.computeGeneralizedGravity(m, d, q), atol=1e-12)


def test_entries_have_their_fields():
    e = distributed_entry("bolt", 1000, 2)
    assert e["agents"] == 3 and set(e) >= {"threads1", "threads2", "aba_us", "aba_cpp_us"}
    assert e["threads2"]["max_error"] < 1e-10
    x = eom_entry(split_model(load_model("bolt")), 1000, 2)
    assert x["threads"] == 2 and len(x["agents_us"]) == 3
    assert 0.0 <= x["worker_share"] <= 1.0 and 0.0 <= x["handoff_timeouts"] <= 1.0
    assert x["handoff_min_us"] is None or x["handoff_min_us"] <= x["handoff_us"]


def test_core_plan_is_list_scheduling_plus_handoff():
    agents = [4.0, 3.0, 2.0, 1.0]
    assert core_plan(agents, 0.0, 1) == 10.0
    assert core_plan(agents, 0.0, 2) == 5.0  # {4, 1}, {3, 2}
    assert core_plan(agents, 0.0, 64) == 4.0  # the slowest agent alone
    assert core_plan(agents, 1.0, 8) == 4.0 + 3.0  # + hand-off x log2(8)
    assert core_plan(agents, None, 8) is None


def test_crossover_is_the_smallest_winning_n():
    pts = [{"n": n, "k": 2, "lumped_us": float(n), "agents_parallel_us": 30.0}
           for n in (12, 24, 36, 48)]
    assert crossover(pts) == {2: 36}
    assert crossover([{**p, "agents_parallel_us": 99.0} for p in pts]) == {2: None}
