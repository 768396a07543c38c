"""The benchmark harness: real properties only (no timing assertions)."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.bench.cases import case_from_urdf, chain_bench_case, robot_case
from aslb_coop.bench.chain import chain_cuts, chain_split, chain_urdf
from aslb_coop.bench.eom import FUNCTIONS, dispatch_overhead, eom_cost
from aslb_coop.bench.symbolic import case_size, eom_functions, pin_state_to_adam
from aslb_coop.bench.timing import Timing, python_overhead, time_calls
from tests.conftest import assert_one_line_error

ROBOT_KEYS = ("lumped_us", "agents_sum_us", "agents_max_us", "lumped_instructions",
              "agents_max_instructions")


def _full(mat: np.ndarray) -> np.ndarray:
    """crba fills the upper triangle only."""
    return np.triu(mat) + np.triu(mat, 1).T


def test_timing_harness_on_tiny_model():
    case = chain_bench_case(3, 1)
    m = case.lumped.model
    d = m.createData()
    q = pin.neutral(m)
    t = time_calls(pin.crba, (m, d, q), n=1000)
    assert isinstance(t, Timing) and t.calls == 1000
    assert 0 < t.min_us <= t.p10_us <= t.median_us <= t.p90_us
    ov = python_overhead(n=1000)
    assert ov.median_us > 0
    disp = dispatch_overhead(1000)
    assert set(disp) == set(FUNCTIONS) and all(x.median_us > 0 for x in disp.values())
    with pytest.raises(ValueError):
        time_calls(pin.crba, (m, d, q), n=0)


def test_chain_split_sizes_and_split_core_agree():
    n, k = 10, 3
    case = chain_bench_case(n, k)
    assert case.lumped.model.nv == 6 + n
    assert case.cuts == chain_cuts(n, k) == ["j5", "j8"]
    nvs = [a.model.nv for a in case.agents]
    assert sum(nvs) == case.lumped.model.nv + 6 * len(case.cuts)
    assert nvs == [10, 9, 9]
    core = chain_split(n, k)  # the bench's agents are the split core's
    assert [a.nv for a in core.agents] == nvs
    assert [a.joints[-3:] for a in core.agents[1:]] == [["j5", "j6", "j7"], ["j8", "j9", "j10"]]
    assert [mc.joints for mc in case.agents[1:]] == [["j5", "j6", "j7"], ["j8", "j9", "j10"]]


def test_agent_urdf_keeps_the_dynamics():
    """The agent below a cut, reloaded from the URDF text the split core writes for it, at the
    state it inherits, has the lumped subtree's inertia: its M block for its own joints equals
    the lumped M block of those joints (the subtree's composite inertias do not depend on
    anything above the cut)."""
    case = case_from_urdf("chain6", chain_urdf(6), True, ["j4"])
    assert [a.floating for a in case.agents] == [True, True]
    assert case.agents[1].joints == ["j4", "j5", "j6"]
    lumped = case.lumped.model
    agent = pin.buildModelFromXML(case.agents[1].urdf, pin.JointModelFreeFlyer())
    assert agent.nv == 9
    rng = np.random.default_rng(3)
    q = pin.integrate(lumped, pin.neutral(lumped), rng.standard_normal(lumped.nv))
    qa = pin.neutral(agent)
    qa[7:] = q[7 + 3:]
    ml = _full(pin.crba(lumped, lumped.createData(), q))
    ma = _full(pin.crba(agent, agent.createData(), qa))
    np.testing.assert_allclose(ma[6:, 6:], ml[9:, 9:], atol=1e-12)


@pytest.mark.parametrize("which", ["chain", "bolt", "panda"])
def test_adam_equals_pinocchio(which, rng):
    """adam's M, C v and G (CasADi) equal Pinocchio's crba, nle - G and G, lumped and per agent
    (bolt: a root agent without joints; panda: fixed base and prismatic fingers)."""
    case = chain_bench_case(7, 2) if which == "chain" else robot_case(which)
    for mc in [case.lumped, *case.agents]:
        m = mc.model
        d = m.createData()
        inertia = None if mc.joints else np.asarray(m.inertias[1].matrix())
        f = eom_functions(mc.urdf, mc.joints, mc.floating, inertia)
        for _ in range(3):
            q = pin.integrate(m, pin.neutral(m), rng.standard_normal(m.nv))
            v = rng.standard_normal(m.nv)
            H, s = pin_state_to_adam(m, q)
            g = pin.computeGeneralizedGravity(m, d, q)
            cv = pin.nonLinearEffects(m, d, q, v) - g
            if not mc.floating:
                args, vargs = (s,), (s, v)
            elif mc.joints:
                args, vargs = (H, s), (H, s, v[:6], v[6:])
            else:
                args, vargs = (H,), (H, v)
            np.testing.assert_allclose(np.array(f["M"](*args)), _full(pin.crba(m, d, q)),
                                       atol=1e-10)
            np.testing.assert_allclose(np.array(f["G"](*args)).ravel(), g, atol=1e-9)
            np.testing.assert_allclose(np.array(f["Cv"](*vargs)).ravel(), cv, atol=1e-9)


def test_adam_fixed_base_equals_pinocchio(rng):
    xml = chain_urdf(4)
    case = case_from_urdf("arm", xml, floating=False, cuts=[])
    m = case.lumped.model
    assert m.nv == 4
    f = eom_functions(case.lumped.urdf, case.lumped.joints, floating=False)
    q, v = rng.standard_normal(4), rng.standard_normal(4)
    d = m.createData()
    np.testing.assert_allclose(np.array(f["M"](q)), _full(pin.crba(m, d, q)), atol=1e-10)
    g = pin.computeGeneralizedGravity(m, d, q)
    np.testing.assert_allclose(np.array(f["G"](q)).ravel(), g, atol=1e-9)
    np.testing.assert_allclose(np.array(f["Cv"](q, v)).ravel(),
                               pin.nonLinearEffects(m, d, q, v) - g, atol=1e-9)


def test_instruction_counts_agents_smaller_on_chain():
    for n, k in ((12, 3), (24, 4)):
        case = chain_bench_case(n, k)
        lumped = case_size(case.lumped)
        agents = [case_size(a) for a in case.agents]
        assert min(lumped.M, lumped.Cv, lumped.G) > 0
        assert all(min(a.M, a.Cv, a.G) > 0 for a in agents)
        assert max(a.total for a in agents) < lumped.total
        assert max(a.M for a in agents) < lumped.M


def test_robot_entry_json_keys():
    from aslb_coop.bench.runner import robot_entry

    case = chain_bench_case(6, 2)
    e = robot_entry(case, 1000, 0, dispatch_overhead(1000))
    for key in ROBOT_KEYS:
        assert key in e and e[key] > 0, key
    assert e["agents_max_us"] <= e["agents_sum_us"]
    assert e["agents_max_instructions"] < e["lumped_instructions"]
    assert len(e["agents"]) == 2 and e["split_core"]["agrees"] is True
    assert e["split_core"]["max_M_error"] < 1e-10
    json.dumps(e)
    assert eom_cost(case, 1000)["calls"] == 1000


def test_cli_bench_json_and_plots(aslb_cli, tmp_path):
    out = tmp_path / "res"
    urdf = tmp_path / "chain5.urdf"
    urdf.write_text(chain_urdf(5))
    res = aslb_cli("bench", "--quick", "--robots", f"bolt,{urdf}", "--only", "robots,chain",
                   "--json", "--out", out)
    assert res.returncode == 0, res.stderr
    data = json.loads(res.stdout)
    bolt = data["robots"]["bolt"]
    for key in ROBOT_KEYS:
        assert bolt[key] > 0, key
    assert bolt["lumped_nv"] == 12 and sorted(bolt["agents_nv"]) == [6, 9, 9]
    by_path = data["robots"][str(urdf)]
    # default split of a chain by path: the base | the whole chain (6 + 5)
    assert by_path["lumped_nv"] == 11 and by_path["agents_nv"] == [6, 11]
    assert 0 < by_path["agents_max_instructions"] <= by_path["lumped_instructions"]
    assert data["machine"]["nproc"] >= 1 and data["overhead"]["python_call_us"] > 0
    assert data["chain"]["points"]
    names = {p.name for p in out.iterdir()}
    assert {"bench.json", "bench.txt", "chain_time_vs_dof.png",
            "robots_lumped_vs_agents.png"} <= names


def test_cli_bench_bad_input(aslb_cli, tmp_path):
    res = aslb_cli("bench", "--robots", "no_such_robot", "--out", tmp_path / "x")
    assert_one_line_error(res, 2, "no_such_robot")
    assert not (tmp_path / "x").exists()
    assert_one_line_error(aslb_cli("bench", "--only", "nonsense"), 2, "section")
    assert_one_line_error(aslb_cli("bench", "--calls", "10"), 2, "calls")


def test_qp_backends_agree_on_a_closed_form_qp():
    """min 1/2 |x - e1|^2 s.t. sum x = 1, x <= 0.6: x = [0.6, 0.2, 0.2] for every backend."""
    from aslb_coop.bench.qp_backends import BACKENDS, RecordedQp, compare
    from aslb_coop.walking.qp import solve_walking_qp
    from coop_common.qp import QpProblem

    prob = QpProblem(np.eye(3), -np.array([1.0, 0.0, 0.0]), np.ones((1, 3)), np.ones(1),
                     np.eye(3), np.full(3, -np.inf), np.full(3, 0.6), name="test.closed_form")
    r = solve_walking_qp(prob)
    expected = np.array([0.6, 0.2, 0.2])
    np.testing.assert_allclose(r.x, expected, atol=1e-8)
    c = compare(RecordedQp(prob.name, prob, 1e-10, r.x, r.status, r.solve_ms), repeats=2)
    assert (c["n"], c["n_eq"], c["n_in"]) == (3, 1, 3)
    for b in BACKENDS:
        assert c[b]["us"] > 0 and c[b]["max_dx"] < 1e-4 and c[b]["violation"] < 1e-4, b


def test_record_qps_sees_the_planner():
    from aslb_coop.bench.qp_backends import record_qps
    from aslb_coop.walking import contact_qp
    from aslb_coop.walking.config import WalkConfig
    cfg = WalkConfig()
    args = (cfg, np.array([0.01, 0.063, 0.1, 0.0]), 2, np.array([0.1, 0.0]))
    with record_qps() as rec:
        contact_qp.plan_contact(*args)
    n = len(rec.qps)
    contact_qp.plan_contact(*args)
    assert len(rec.qps) == n  # nothing recorded outside the block
    assert len(rec.qps) == cfg.nn_search_max - cfg.Nn_min + 1  # one QP per searched horizon
    assert {q.name for q in rec.qps} == {"contact_qp.solve_contact"}


def test_sections_run_or_report_unavailable():
    from aslb_coop.bench.markdown import performance_md
    from aslb_coop.bench.runner import BenchConfig, guarded, run_all

    bad = guarded(lambda: 1 / 0)
    assert bad["unavailable"].startswith("ZeroDivisionError")
    cfg = BenchConfig.make(["bolt", "no_such_robot"], quick=True)
    cfg.sections = ["robots", "coupled"]
    cfg.qp_repeats = 3
    res = run_all(cfg, command="test")
    assert "unavailable" in res["robots"]["no_such_robot"]
    assert "unavailable" in res["coupled"]["no_such_robot"]
    bolt = res["coupled"]["bolt"]
    assert bolt["aba_us"] > 0 and bolt["methods"]
    for m in bolt["methods"].values():  # the split core's QP reproduces ABA
        assert m["max_accel_error"] < 1e-8
    md = performance_md(res)
    assert res["machine"]["cpu_model"] in md and "`test`" in md and "nproc" in md
    json.dumps(res)


def test_coupled_entry_reaches_the_certificate_tolerance():
    """The bench's states are the certificate's (within joint limits): every method's error
    against ABA is below its tolerance, and the note names a method that is not."""
    from aslb_coop.bench.qp import coupled_entry
    from aslb_coop.bench.report import accuracy_notes
    from aslb_coop.robots.loading import load_model

    r = coupled_entry(load_model("bolt"), 4, 5)
    assert r["tolerance"] == 1e-8 and r["max_abs_accel"] > 0
    assert all(m["within_tolerance"] and m["max_accel_error"] < 1e-8
               for m in r["methods"].values()), r["methods"]
    assert accuracy_notes({"bolt": r}) == []
    r["methods"]["kkt_dense"].update(max_accel_error=2e-8, within_tolerance=False)
    (note,) = accuracy_notes({"bolt": r})
    assert "bolt kkt_dense" in note and "2.0e-08" in note and "1e-08" in note
