"""CasADi code generation: compiled == interpreted, cache hits, atomic files, no-compiler
fallback (said once), and the controllers still solving without a compiler."""

from __future__ import annotations

import logging
import multiprocessing as mp
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from coop_common import codegen
from uav_ugv.control.lmpc import Lmpc
from uav_ugv.control.nmpc import NmpcConfig
from uav_ugv.control.rti import RtiNmpc
from uav_ugv.vehicles.params import QuadParams

QP = QuadParams.from_urdf()
needs_cc = pytest.mark.skipif(codegen.find_compiler() is None, reason="no C compiler")


def _funcs(scale=1.0):
    x = ca.SX.sym("x", 3)
    y = ca.SX.sym("y", 2)
    f = ca.Function("cg_f", [x, y], [ca.sin(x) * y[0] + scale, ca.dot(x, x) * ca.exp(y[1])])
    g = ca.Function("cg_g", [x], [ca.jacobian(ca.sin(x) * ca.cos(x[0]), x)])
    return [f, g]


@needs_cc
def test_compiled_equals_interpreted_and_second_build_is_a_cache_hit(tmp_path, rng):
    funcs = _funcs()
    first = codegen.compile_functions(funcs, "cgtest", cache=tmp_path)
    assert first.compiled and not first.cache_hit and first.build_s > 0
    assert first.path is not None and first.path.exists()
    for _ in range(5):
        x, y = rng.normal(size=3), rng.normal(size=2)
        for f in funcs:
            args = [x, y][: f.n_in()]
            for a, b in zip(f.call(args), first[f.name()].call(args), strict=True):
                np.testing.assert_allclose(np.array(b), np.array(a), rtol=1e-14, atol=1e-15)
    second = codegen.compile_functions(_funcs(), "cgtest", cache=tmp_path)
    assert second.compiled and second.cache_hit and second.build_s == 0.0
    assert second.path == first.path
    # another problem (another source) is another object; no temporary file is left behind
    third = codegen.compile_functions(_funcs(scale=2.0), "cgtest", cache=tmp_path)
    assert third.path != first.path and not third.cache_hit
    assert sorted(p.suffix for p in tmp_path.iterdir() if p.suffix != ".lock") == [
        ".c", ".c", ".so", ".so"]


def _build(cache: str, q) -> None:
    res = codegen.compile_functions(_funcs(scale=3.0), "cgrace", cache=Path(cache))
    q.put((res.compiled, str(res.path), res.cache_hit))


@needs_cc
def test_concurrent_builds_of_the_same_object(tmp_path):
    """Two processes building the same object at once: one builds, the other waits and
    reuses it; both load a complete object."""
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    procs = [ctx.Process(target=_build, args=(str(tmp_path), q)) for _ in range(2)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(60)
    got = [q.get(timeout=5) for _ in procs]
    assert all(ok for ok, _, _ in got) and len({p for _, p, _ in got}) == 1
    assert sorted(hit for _, _, hit in got) == [False, True]  # built once, reused once
    res = codegen.compile_functions(_funcs(scale=3.0), "cgrace", cache=tmp_path)
    assert res.cache_hit
    np.testing.assert_allclose(np.array(res["cg_f"](np.ones(3), np.ones(2))[0]).ravel(),
                               np.sin(1.0) + 3.0)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".") and p.suffix != ".lock"]


def test_cache_folder_follows_xdg_and_override(monkeypatch, tmp_path):
    monkeypatch.delenv(codegen.CACHE_ENV, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert codegen.cache_dir() == tmp_path / "coop-codegen"
    monkeypatch.setenv(codegen.CACHE_ENV, str(tmp_path / "x"))
    assert codegen.cache_dir() == tmp_path / "x"


def _no_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))  # an empty folder: no cc, no gcc
    monkeypatch.delenv("CC", raising=False)
    codegen.forget_said()


def test_no_compiler_falls_back_and_says_so_once(monkeypatch, tmp_path, caplog):
    _no_compiler(monkeypatch, tmp_path)
    assert codegen.find_compiler() is None
    with caplog.at_level(logging.WARNING, logger=codegen.LOG.name):
        a = codegen.compile_functions(_funcs(), "cgnone", cache=tmp_path / "c")
        b = codegen.compile_functions(_funcs(), "cgnone", cache=tmp_path / "c")
    assert not a.compiled and not b.compiled and "no C compiler" in a.reason
    lines = [r for r in caplog.records if r.name == codegen.LOG.name]
    assert len(lines) == 1 and "\n" not in lines[0].getMessage()
    assert not (tmp_path / "c").exists()
    x, y = np.ones(3), np.ones(2)
    np.testing.assert_allclose(np.array(a["cg_f"](x, y)[0]).ravel(), np.sin(1.0) + 1.0)


def test_switch_disables_compilation(monkeypatch):
    monkeypatch.setenv(codegen.NO_COMPILE_ENV, "1")
    codegen.forget_said()
    assert codegen.find_compiler() is None
    assert "disabled" in codegen.compile_functions(_funcs(), "cgoff").reason


def test_controllers_solve_without_a_compiler(monkeypatch, tmp_path):
    """RTI NMPC and LMPC on interpreted functions give the compiled ones' answers."""
    x = np.zeros(12)
    x[2] = -1.0
    ref = np.zeros((10, 12))
    ref[:, :3] = [2.0, 1.0, -1.2]
    lref = np.tile(x, (14, 1))
    lref[:, 0] = 0.2
    u = np.array([QP.hover_thrust, 0, 0, 0])
    with_cc = (RtiNmpc(QP, NmpcConfig()).solve(x, ref), Lmpc(QP).solve(x, u, lref))
    _no_compiler(monkeypatch, tmp_path)
    monkeypatch.setenv(codegen.CACHE_ENV, str(tmp_path / "cache"))
    rt, lm = RtiNmpc(QP, NmpcConfig()), Lmpc(QP)
    assert not rt.code.compiled and not lm.code.compiled
    a, b = rt.solve(x, ref), lm.solve(x, u, lref)
    assert a.ok and b.ok
    np.testing.assert_allclose(a.u_plan, with_cc[0].u_plan, atol=1e-9)
    np.testing.assert_allclose(b.u, with_cc[1].u, atol=1e-9)


def test_dock_json_reports_the_builds_apart_from_solve_times(uav_cli):
    import json

    res = uav_cli("dock", "--scenario", "long-range", "--duration", "1", "--json")
    assert res.returncode in (0, 1), res.stderr
    summary = json.loads(res.stdout)
    names = {b["name"] for b in summary["codegen"]}
    assert names == {"uav_ugv_rti", "uav_ugv_lmpc"}
    for b in summary["codegen"]:
        assert b["build_s"] >= 0.0 and (b["compiled"] or b["reason"])
    assert summary["nmpc_solve_ms"]["count"] >= 3  # RTI triggers every 0.3 s
