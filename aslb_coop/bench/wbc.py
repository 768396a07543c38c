"""Bench section ``wbc``: the cooperative whole-body QP per control tick against the lumped QP
of the same tasks, in the same run, for the ASLB, Bolt, solo12 and Talos.

Per robot and formulation: the model terms (the agents' M_i, h_i, consensus rows and contact
Jacobians; or the lumped M, h and Jacobians), the QP alone (values update + warm-started
ProxSuite solve) and the whole tick (terms + tasks + QP) [us, median]. States are drawn near
the robot's standing posture; every contact is in stance; the tasks are those of the QP's
certificate (posture of every actuated joint, CoM, base orientation). The QP's size (variables,
equalities, inequalities) is reported beside its time.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from aslb_coop.bench.timing import time_calls
from aslb_coop.wbc.layout import WbcLayout
from aslb_coop.wbc.qp import CooperativeWbc, Task, WbcSettings
from aslb_coop.wbc.tasks import posture_com_orientation
from aslb_coop.wbc.terms import ModelTerms

ROBOTS = ("aslb", "bolt", "solo12", "talos")
PATH_LEN = 20


def _split_formulations(name: str, rng) -> dict[str, Any]:
    """(measure, tasks, layout) of the cooperative and the lumped QP of a profiled robot."""
    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_robot
    from aslb_coop.wbc.profile import actuated_joints, get_profile, srdf_path, srdf_state
    from aslb_coop.wbc.split_terms import SplitRobot

    prof = get_profile(name)
    model = load_robot(prof.robot).model
    act = actuated_joints(prof, model)
    path = srdf_path(prof)
    q0 = srdf_state(path, model, prof.state) if path and prof.state else pin.neutral(model)
    states = _state_path(lambda x: pin.integrate(model, q0, x), model.nv, rng)
    out: dict[str, Any] = {"nv": int(model.nv)}
    for key, cuts in (("cooperative", None), ("lumped", [])):
        rob = SplitRobot(split_model(model, cuts), list(prof.contacts), act)
        targets = rng.standard_normal(len(act) + 6)

        def tasks(rob=rob, targets=targets) -> list[Task]:
            return posture_com_orientation(rob, act, targets)

        out[key] = (lambda i, rob=rob: rob.measure(*states[i]), tasks, rob.layout)
    out["contacts"] = [c.name for c in prof.contacts]
    return out


def _aslb_formulations(rng) -> dict[str, Any]:
    """The ASLB's three reduced agents (the walking controller's terms) and its lumped model."""
    from aslb_coop.control.gait import GaitConfig
    from aslb_coop.control.walk_robot import AslbWalkRobot
    from aslb_coop.robots.aslb.closed_loop import active_to_tree, tree_to_active, velocity_map
    from aslb_coop.robots.aslb.wbc_terms import aslb_lumped_layout, aslb_lumped_terms

    robot = AslbWalkRobot()
    q, _ = robot.standing_state(None, GaitConfig())
    m = robot.wm.model
    q_a0 = tree_to_active(q, m)
    active = _state_path(lambda x: np.r_[q_a0[:7], q_a0[7:] + x[6:]], 12, rng)
    tree = [(active_to_tree(qa, m), velocity_map(qa, m) @ va) for qa, va in active]
    out: dict[str, Any] = {"nv": 12, "contacts": ["right", "left"]}
    for key, lay, measure in (("cooperative", robot.layout,
                               lambda i: robot.measure(*tree[i]).terms),
                              ("lumped", aslb_lumped_layout(),
                               lambda i: aslb_lumped_terms(*active[i]))):
        r = rng.standard_normal(12)
        rows = np.eye(lay.n)
        cols = [lay.agent[a].start + j for a, j in lay.tau_dofs]

        def tasks(rows=rows, cols=cols, lay=lay, r=r) -> list[Task]:
            return [Task(rows[lay.agent[0].start:lay.agent[0].start + 6], r[:6], 1.0),
                    Task(rows[cols], r[6:], 1.0)]

        out[key] = (measure, tasks, lay)
    return out


def _state_path(place: Callable[[np.ndarray], np.ndarray], nv: int, rng,
                k: int = PATH_LEN) -> list[tuple[np.ndarray, np.ndarray]]:
    """k states along a smooth random path (2 ms apart) near the nominal configuration."""
    x = 0.05 * rng.standard_normal(nv)
    v = 0.2 * rng.standard_normal(nv)
    out = []
    for _ in range(k):
        out.append((place(x), v.copy()))
        x = x + 0.002 * v
    return out


def _time_formulation(measure: Callable[[int], ModelTerms], tasks: Callable[[], list[Task]],
                      layout: WbcLayout, contacts: list[str], n: int) -> dict[str, Any]:
    """Median times [us] over a path of states, each call at the next state (warm start from
    the previous tick, as at control rate)."""
    qp = CooperativeWbc(layout, WbcSettings(tau_max=1e4, f_max=1e5))
    stance = {c: True for c in contacts}
    terms = [measure(i) for i in range(PATH_LEN)]
    task_list = tasks()
    statuses = [qp.solve(t, stance, task_list).status for t in terms]
    it = {"i": 0}

    def nxt() -> int:
        it["i"] = (it["i"] + 1) % PATH_LEN
        return it["i"]

    return {
        "n_variables": layout.n, "n_eq": qp.n_eq, "n_in": qp.n_in,
        "terms_us": time_calls(lambda: measure(nxt()), n=n, warmup=5).median_us,
        "qp_us": time_calls(lambda: qp.solve(terms[nxt()], stance, task_list), n=n,
                            warmup=5).median_us,
        "tick_us": time_calls(lambda: qp.solve(measure(nxt()), stance, tasks()), n=n,
                              warmup=5).median_us,
        "solved": all(s in ("PROXQP_SOLVED",) for s in statuses),
    }


def run(cfg) -> dict[str, Any]:
    """The section: per robot, both formulations and their torque agreement."""
    n = 50 if cfg.quick else 300
    rng = np.random.default_rng(cfg.seed)
    out: dict[str, Any] = {"calls": n}
    for name in ROBOTS:
        forms = _aslb_formulations(rng) if name == "aslb" else _split_formulations(name, rng)
        entry: dict[str, Any] = {"lumped_nv": forms["nv"]}
        for key in ("cooperative", "lumped"):
            measure, tasks, layout = forms[key]
            entry[key] = _time_formulation(measure, tasks, layout, forms["contacts"], n)
        coop, lump = entry["cooperative"], entry["lumped"]
        entry["agents"] = len(forms["cooperative"][2].agent_nv)
        entry["tick_ratio"] = coop["tick_us"] / lump["tick_us"]
        entry["qp_ratio"] = coop["qp_us"] / lump["qp_us"]
        out[name] = entry
    out["table"] = table(out)
    return out


def table(sec: dict[str, Any]) -> list[str]:
    """The section as text: per robot, both formulations' sizes and times [us]."""
    from aslb_coop.bench.report import text_table

    rows = []
    for name in ROBOTS:
        e = sec.get(name)
        if not isinstance(e, dict):
            continue
        for key in ("cooperative", "lumped"):
            f = e[key]
            rows.append([name, e["lumped_nv"], key, f["n_variables"], f["n_eq"], f["n_in"],
                         f["terms_us"], f["qp_us"], f["tick_us"]])
    head = ["robot", "nv", "QP", "vars", "eq", "in", "terms us", "QP us", "tick us"]
    return ([f"whole-body QP per tick, cooperative (agents) vs lumped, same tasks, median of "
             f"{sec.get('calls')} calls"] + text_table(head, rows))


__all__ = ["ROBOTS", "run"]
