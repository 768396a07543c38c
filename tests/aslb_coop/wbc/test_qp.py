"""The generic cooperative whole-body QP against independent references: the lumped robot's QP
of the same tasks (one M, h), Pinocchio's RNEA with the contact forces, the ASLB's former
48-variable QP on recorded ticks, and the wrench cone against forces at the sole's corners."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.core.split import split_model
from aslb_coop.robots.aslb.wbc_terms import (
    aslb_layout,
    aslb_lumped_layout,
    aslb_lumped_terms,
    aslb_terms,
)
from aslb_coop.robots.loading import load_robot
from aslb_coop.wbc.profile import actuated_joints, get_profile, srdf_path, srdf_state
from aslb_coop.wbc.qp import CooperativeWbc, Task, WbcSettings, wrench_cone
from aslb_coop.wbc.split_terms import SplitRobot
from aslb_coop.wbc.tasks import posture_com_orientation
from tests.conftest import DATA

EXACT = WbcSettings(reg_a=0.0, reg_w=0.0, tau_max=1e4, f_max=1e5, eps=1e-11, mu=1.0,
                    max_iter=1000)


def _tasks(rob: SplitRobot, act: list[str], rng) -> list[Task]:
    """Posture of every actuated joint, CoM and base orientation: full rank in ddq."""
    return posture_com_orientation(rob, act, rng.normal(size=len(act) + 6))


def _lumped_residual(model, q, v, ddq, prof, sol, act) -> float:
    """|RNEA(q, v, ddq) - sum J_c' f_c - S tau|: the lumped equations of motion."""
    d = model.createData()
    pin.computeJointJacobians(model, d, q)
    pin.updateFramePlacements(model, d)
    gen = pin.rnea(model, d, q, v, ddq).copy()
    for c in prof.contacts:
        ref = pin.LOCAL_WORLD_ALIGNED if c.kind == "point" else pin.LOCAL
        J = pin.getFrameJacobian(model, d, model.getFrameId(c.frame), ref)[:c.dim]
        gen -= J.T @ sol.force(c.name)
    for i, j in enumerate(act):
        gen[model.joints[model.getJointId(j)].idx_v] -= sol.tau[i]
    return float(np.abs(gen).max())


@pytest.mark.parametrize("name", ["bolt", "solo12", "talos", "a1"])
def test_cooperative_equals_lumped_and_rnea(name):
    """At random states and contact sets the cooperative QP's torques equal the lumped QP's
    (<= 1e-6), and its solution satisfies the lumped EoM (RNEA, <= 1e-8)."""
    prof = get_profile(name)
    model = load_robot(prof.robot).model
    act = actuated_joints(prof, model)
    q0 = srdf_state(srdf_path(prof), model, prof.state)
    coop = SplitRobot(split_model(model), list(prof.contacts), act)
    lumped = SplitRobot(split_model(model, []), list(prof.contacts), act)
    assert len(coop.layout.agent_nv) > 1 and len(lumped.layout.agent_nv) == 1
    rng = np.random.default_rng(7)
    for sample in range(3):
        q = pin.integrate(model, q0, 0.1 * rng.normal(size=model.nv))
        v = 0.5 * rng.normal(size=model.nv)
        stance = {c.name: bool(rng.random() < 0.6) for c in prof.contacts}
        stance[prof.contacts[sample % len(prof.contacts)].name] = True
        seed = int(rng.integers(1 << 30))
        sols = []
        for rob in (coop, lumped):
            terms = rob.measure(q, v)
            sol = CooperativeWbc(rob.layout, EXACT).solve(
                terms, stance, _tasks(rob, act, np.random.default_rng(seed)))
            assert sol.ok, sol.status
            sols.append(sol)
        scale = max(1.0, float(np.abs(sols[1].tau).max()))
        assert np.abs(sols[0].tau - sols[1].tau).max() <= 1e-6 * scale
        for c in prof.contacts:
            if not stance[c.name]:
                assert np.abs(sols[0].force(c.name)).max() < 1e-9
        ddq = coop.lumped_accel(sols[0].x)
        assert np.abs(ddq - lumped.lumped_accel(sols[1].x)).max() <= 1e-6 * max(
            1.0, float(np.abs(ddq).max()))
        assert _lumped_residual(model, q, v, ddq, prof, sols[0], act) <= 1e-8 * scale


def test_aslb_cooperative_equals_lumped():
    """The ASLB's three reduced agents against its active-coordinate lumped model (eq. 21)."""
    from aslb_coop.control.measure import WbcModel
    from aslb_coop.robots.aslb.closed_loop import tree_to_active, velocity_map
    from aslb_coop.simulate.rollout import aslb_sim_model

    wm = WbcModel(aslb_sim_model())
    rng = np.random.default_rng(2)
    d = np.load(DATA / "wbc_aslb_ticks.npz")
    for k in (3, 12, 30):
        q = d[f"t{k}_q"]
        q_a = tree_to_active(q, wm.model)
        v_a = np.r_[d[f"t{k}_v"][:6], d[f"t{k}_v"][wm.sim.act_v]] + 0.3 * rng.normal(size=12)
        me = wm.measure(q, velocity_map(q_a, wm.model) @ v_a)
        seed = int(rng.integers(1 << 30))
        sols = []
        for lay, terms, base in ((aslb_layout(), me.terms, 0),
                                 (aslb_lumped_layout(), aslb_lumped_terms(me.q_a, me.v_a), 0)):
            r = np.random.default_rng(seed).normal(size=12)
            rows = np.eye(lay.n)
            tasks = [Task(rows[lay.agent[base].start:lay.agent[base].start + 6], r[:6], 1.0)]
            joint_cols = [lay.agent[a].start + j for a, j in lay.tau_dofs]
            tasks.append(Task(rows[joint_cols], r[6:], 1.0))
            stance = {"right": True, "left": bool(k % 2)}
            sol = CooperativeWbc(lay, EXACT).solve(terms, stance, tasks)
            assert sol.ok
            sols.append(sol)
        assert np.abs(sols[0].tau - sols[1].tau).max() <= 1e-6 * max(
            1.0, float(np.abs(sols[1].tau).max()))


def test_aslb_recorded_ticks_reproduce_former_qp():
    """Ticks recorded from the ASLB walk with the former 48-variable QP (start, single and
    double support, ramped unloading), each solved cold by it: the generic QP returns the
    same solution (<= 1e-8)."""
    d = np.load(DATA / "wbc_aslb_ticks.npz")
    keys = ("mu", "margin", "f_min", "f_max", "tau_max", "kd_slip", "eps", "max_iter", "reg_a",
            "reg_w", "reg_f", "reg_tau")
    s = dict(zip(keys, d["settings"].tolist(), strict=True))
    s["max_iter"] = int(s["max_iter"])
    worst = 0.0
    for k in range(int(d["n"])):
        qp = CooperativeWbc(aslb_layout(), WbcSettings(**s))  # cold, as the recorded solve
        p = f"t{k}_"
        legs = ("right", "left")
        terms = aslb_terms([d[p + f"M{i}"] for i in range(3)], [d[p + f"b{i}"] for i in range(3)],
                           {g: d[p + f"Jw_{g}"] for g in legs},
                           {g: d[p + f"drift_{g}"] for g in legs},
                           {g: d[p + f"vf_{g}"] for g in legs}, {g: d[p + f"pf_{g}"] for g in legs})
        stance = {g: bool(d[p + f"stance_{g}"]) for g in legs}
        fmax = {g: float(d[p + f"fmax_{g}"]) for g in legs if np.isfinite(d[p + f"fmax_{g}"])}
        tasks = [Task(d[p + "taskJ"], d[p + "taskr"], d[p + "taskw"])]
        sol = qp.solve(terms, stance, tasks, fmax or None)
        assert sol.ok
        worst = max(worst, float(np.abs(sol.x - d[p + "x_cold"]).max()))
    assert worst <= 1e-8


def test_wrench_cone_is_the_sum_of_corner_forces():
    """Wrenches of forces inside the friction pyramid at the four sole corners lie in the
    cone (Caron, Pham & Nakamura 2015); wrenches with the CoP outside the sole do not."""
    mu, X, Y = 0.6, 0.1, 0.06
    C = wrench_cone(mu, X, Y)
    rng = np.random.default_rng(0)
    corners = np.array([[sx * X, sy * Y, 0.0] for sx in (1, -1) for sy in (1, -1)])
    for _ in range(200):
        w = np.zeros(6)
        for p in corners:
            fz = rng.random()
            f = np.array([rng.uniform(-mu, mu) * fz, rng.uniform(-mu, mu) * fz, fz])
            w[:3] += f
            w[3:] += np.cross(p, f)
        assert np.all(C[:-1] @ w <= 1e-12)
    w = np.array([0.0, 0.0, 1.0, 0.0, -1.2 * X, 0.0])  # CoP at x = 1.2 X
    assert np.any(C @ w > 0)
    w = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 1.05 * mu * (X + Y)])  # beyond the yaw bound
    assert np.any(C @ w > 0)
