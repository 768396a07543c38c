"""A flat sole in the Pinocchio simulator (its four corners as Coulomb point contacts,
:mod:`aslb_coop.engines.sole`) against closed forms: a box resting on the plane carries its
weight with the centre of pressure under its CoM, and a box sliding decelerates at mu g and
stops after v0^2 / (2 mu g)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.engines.sole import Sole
from aslb_coop.simulate.contact import SLIDE
from aslb_coop.simulate.integrator import SimSettings, initial_contacts, step
from aslb_coop.simulate.model import build_sim_model, evaluate_positions

MASS, HL, HW, H = 3.0, 0.10, 0.065, 0.04   # [kg, m]: the box and its sole half sizes
G = 9.81


def box_sim(com_xy=(0.0, 0.0)):
    """A free box whose bottom face is a Talos-sized sole; its CoM offset by ``com_xy``."""
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    inertia = pin.Inertia.FromBox(MASS, 2 * HL, 2 * HW, 2 * H)
    lever = np.array([com_xy[0], com_xy[1], H])
    m.appendBodyToJoint(j, pin.Inertia(MASS, lever, inertia.inertia), pin.SE3.Identity())
    sole = Sole("sole", "root", j, pin.SE3.Identity(), HL, HW)
    corners = {n: (j, pin.SE3(np.eye(3), c))
               for n, c in zip(sole.corner_names(), sole.corners_joint(), strict=True)}
    return build_sim_model(m, [], corners, [], 0.0), sole


def run(sim, q, v, mu, t_end, h=1e-3):
    """Steps from (q, v); the corners start sliding if the box moves (else sticking)."""
    s = SimSettings(h=h, mu=mu)
    contacts = initial_contacts(sim, q, tol=1e-9)
    if np.any(v[:2]):
        for c in contacts.values():
            c.mode, c.fdir = SLIDE, -np.r_[v[:2], 0.0] / np.linalg.norm(v[:2])
    out = []
    for _ in range(int(round(t_end / h))):
        q, v, _, _, info = step(sim, q, v, np.zeros(sim.nv), contacts, s)
        out.append((q.copy(), v.copy(), dict(info.forces)))
    return out, contacts


@pytest.mark.parametrize("com_xy", [(0.0, 0.0), (0.04, -0.02)])
def test_resting_box_carries_its_weight_with_the_cop_under_its_com(com_xy):
    sim, _ = box_sim(com_xy)
    q = pin.neutral(sim.model)
    log, contacts = run(sim, q, np.zeros(sim.nv), 0.7, 0.2)
    q1, v1, forces = log[-1]
    p = evaluate_positions(sim, q1)[4]
    f = np.array([forces[n] for n in sorted(forces)])
    pts = np.array([p[n] for n in sorted(forces)])
    assert np.allclose(f.sum(axis=0), [0.0, 0.0, MASS * G], atol=1e-6)
    cop = (pts[:, :2] * f[:, 2:3]).sum(axis=0) / f[:, 2].sum()
    assert np.allclose(cop, com_xy, atol=1e-6)
    assert np.all(f[:, 2] >= 0.0)
    assert np.abs(v1).max() < 1e-9 and abs(q1[2]) < 1e-9   # at rest on the plane
    assert all(c.mode == "stick" for c in contacts.values())


@pytest.mark.parametrize("mu", [0.3, 0.7])
def test_sliding_box_decelerates_at_mu_g(mu):
    sim, _ = box_sim()
    q = pin.neutral(sim.model)
    v0 = 1.0
    v = np.zeros(sim.nv)
    v[0] = v0
    t_stop = v0 / (mu * G)
    log, _ = run(sim, q, v, mu, t_stop + 0.1)
    h = 1e-3
    vx = np.array([s[1][0] for s in log])
    i_mid = int(0.5 * t_stop / h)
    decel = (vx[i_mid - 20] - vx[i_mid + 20]) / (40 * h)
    assert decel == pytest.approx(mu * G, rel=1e-3)
    stopped = int(np.argmax(np.abs(vx) < 1e-6))
    assert stopped * h == pytest.approx(t_stop, abs=2 * h)
    dist = log[-1][0][0]
    # semi-implicit Euler travels h v_{k+1} per step: v0^2 / (2 mu g) less up to v0 h / 2
    assert dist == pytest.approx(v0 ** 2 / (2 * mu * G) - v0 * h / 2, abs=0.1 * v0 * h)
    assert np.abs(vx[-50:]).max() < 1e-6   # it sticks once stopped
