"""Compiled agents' EoM (adam -> CasADi C -> gcc) vs Pinocchio; threaded map vs sequential."""

from __future__ import annotations

import logging
import os

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.bench.cases import robot_case
from aslb_coop.bench.eom import random_state
from aslb_coop.bench.parallel import ParallelEom, pack_state, unpack
from coop_common import codegen


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    old = os.environ.get(codegen.CACHE_ENV)
    os.environ[codegen.CACHE_ENV] = str(tmp_path_factory.mktemp("casadi_cache"))
    yield os.environ[codegen.CACHE_ENV]
    if old is None:
        del os.environ[codegen.CACHE_ENV]
    else:
        os.environ[codegen.CACHE_ENV] = old


@pytest.fixture(scope="module", params=["bolt", "ur5"])
def compiled(request, cache):
    if codegen.find_compiler() is None:
        pytest.skip("no C compiler")
    return ParallelEom(robot_case(request.param))


def _pinocchio(model, q, v):
    d = model.createData()
    m = pin.crba(model, d, q)
    g = pin.computeGeneralizedGravity(model, d, q).copy()
    cv = pin.nonLinearEffects(model, d, q, v) - g
    return np.triu(m) + np.triu(m, 1).T, cv, g


def test_compiled_functions_equal_pinocchio(compiled, rng):
    pe = compiled
    assert pe.compiled.compiled
    assert str(pe.compiled.path).startswith(os.environ[codegen.CACHE_ENV])
    for fn, eom, mc in [(pe.lumped, pe.lumped_eom, pe.case.lumped),
                        *zip(pe.agents, pe.eoms, pe.case.agents, strict=True)]:
        q, v = random_state(mc.model, rng)
        m, cv, g = unpack(eom, fn(pack_state(eom, mc.model, q, v)))
        m_ref, cv_ref, g_ref = _pinocchio(mc.model, q, v)
        np.testing.assert_allclose(m, m_ref, atol=1e-10)
        np.testing.assert_allclose(cv, cv_ref, atol=1e-9)
        np.testing.assert_allclose(g, g_ref, atol=1e-10)


def test_threaded_map_equals_sequential(compiled, rng):
    pe = compiled
    q, v = random_state(pe.case.lumped.model, rng)
    _, xs, big = pe.inputs(q, v, rng)
    par, ser = np.asarray(pe.parallel(big)), np.asarray(pe.serial(big))
    for j, y in enumerate(pe.sequential(xs)):
        y = np.asarray(y).reshape(-1)
        np.testing.assert_array_equal(par[:len(y), j], y)
        np.testing.assert_array_equal(ser[:len(y), j], y)
        assert not par[len(y):, j].any()


def test_library_is_cached(compiled):
    again = ParallelEom(compiled.case)
    assert again.compiled.cache_hit and again.compiled.path == compiled.compiled.path


def test_fallback_without_compiler_is_interpreted(monkeypatch, rng, cache, caplog):
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setattr(codegen.shutil, "which", lambda _name: None)
    codegen.forget_said()
    case = robot_case("bolt")
    with caplog.at_level(logging.WARNING, logger=codegen.LOG.name):
        pe = ParallelEom(case)
    assert [r for r in caplog.records if "no C compiler" in r.getMessage()]
    assert not pe.compiled.compiled and pe.compiled.path is None
    mc, eom = case.agents[1], pe.eoms[1]
    q, v = random_state(mc.model, rng)
    m, cv, g = unpack(eom, pe.agents[1](pack_state(eom, mc.model, q, v)))
    m_ref, cv_ref, g_ref = _pinocchio(mc.model, q, v)
    np.testing.assert_allclose(m, m_ref, atol=1e-10)
    np.testing.assert_allclose(cv + g, cv_ref + g_ref, atol=1e-9)


@pytest.mark.slow
def test_bench_rows(monkeypatch, cache):
    """The runner carries robots.<r>.agents_parallel_us and coupled.<r>.methods.distributed."""
    import json

    from aslb_coop.bench import parallel
    from aslb_coop.bench.runner import BenchConfig, run_all

    sweep = parallel.chain_sweep
    monkeypatch.setattr(parallel, "chain_sweep", lambda ns, k, calls: sweep([6], k, 50))
    cfg = BenchConfig.make(["bolt"], quick=True)
    cfg.sections, cfg.calls, cfg.qp_repeats = ["robots", "coupled", "agents_parallel"], 1000, 3
    res = run_all(cfg, command="test")
    assert res["robots"]["bolt"]["agents_parallel_us"] > 0
    dist = res["coupled"]["bolt"]["methods"]["distributed"]
    assert dist["total_us"] > 0 and dist["max_accel_error"] < 1e-10
    sec = res["agents_parallel"]
    assert sec["chain"]["points"][0]["n"] == 6
    assert sec["robots"]["bolt"]["parallel_vs_sequential_max_abs"] == 0.0
    assert any(line.lstrip().startswith("chain6") for line in sec["table"])
    json.dumps(res)
