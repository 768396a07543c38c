"""Coulomb contact events of the simulator: the end of a slide, and touchdown impacts next to a
loaded sticking foot (the friction cone checked on the step's total impulse)."""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.simulate import SimSettings, step
from aslb_coop.simulate.contact import FREE, SLIDE, STICK, FootContact
from aslb_coop.simulate.integrator import initial_contacts, slide_reverses
from aslb_coop.simulate.model import build_sim_model, evaluate_positions

G = 9.81


def point_mass_sim():
    """A 1 kg point mass on the ground z = 0 (three prismatic joints), its one 'foot'."""
    m, j = pin.Model(), 0
    for ax in ("PX", "PY", "PZ"):
        j = m.addJoint(j, getattr(pin, f"JointModel{ax}")(), pin.SE3.Identity(),
                       f"slide_{ax[1].lower()}")
    m.appendBodyToJoint(j, pin.Inertia.FromSphere(1.0, 0.01), pin.SE3.Identity())
    return build_sim_model(m, [], {"foot": (j, pin.SE3.Identity())}, ["slide_x"], 0.0)


def push_block(mu: float, v0: float, push: float, seconds: float):
    """Push the sliding (v0 > 0, +x) or resting point mass with ``push`` [N] along +x.
    Returns (x [m], v [m/s], modes per step, accelerations per step)."""
    sim = point_mass_sim()
    s = SimSettings(mu=mu)
    q, v = np.zeros(3), np.array([v0, 0.0, 0.0])
    contacts = initial_contacts(sim, q)
    if v0 > 0:
        contacts["foot"].mode, contacts["foot"].fdir = SLIDE, np.array([-1.0, 0.0, 0.0])
    tau = np.array([push, 0.0, 0.0])
    modes, acc = [], []
    for _ in range(int(round(seconds / s.h))):
        q, v, _, _, info = step(sim, q, v, tau, contacts, s)
        modes.append(contacts["foot"].mode)
        acc.append(info.accel[0])
    return float(q[0]), float(v[0]), modes, np.array(acc)


@pytest.mark.parametrize("mu", [0.4, 0.7])
@pytest.mark.parametrize("v0", [1e-3, 5e-3, 0.1])
def test_slide_under_half_the_friction_limit_stops_after_the_coulomb_distance(mu, v0):
    """Pushed with P = mu m g / 2, the mass decelerates at (mu m g - P)/m and stops after
    v0^2 / (2 (mu g - P/m)); semi-implicit Euler gets that distance to within one step of
    travel at the initial speed, v0 h. Then it sticks and stays at rest."""
    h = SimSettings().h
    x, v, modes, _ = push_block(mu, v0, 0.5 * mu * G, 0.5)
    stop = v0**2 / (2 * (mu * G - 0.5 * mu * G))
    assert abs(x - stop) <= v0 * h
    t_stop = v0 / (0.5 * mu * G)
    n_stop = int(np.ceil(t_stop / h)) + 1
    assert all(m == STICK for m in modes[n_stop:])
    assert abs(v) < 1e-12


@pytest.mark.parametrize("v0", [0.0, 0.01])
def test_slide_above_the_friction_limit_accelerates_at_the_coulomb_rate(v0):
    """Pushed with F = 1.5 mu m g the mass slides (from rest too) with a = (F - mu m g)/m."""
    mu = 0.4
    F = 1.5 * mu * G
    x, v, modes, acc = push_block(mu, v0, F, 0.2)
    a = (F - mu * G) / 1.0
    assert all(m == SLIDE for m in modes)
    assert np.abs(acc - a).max() < 1e-9 * a
    assert v == pytest.approx(v0 + a * 0.2, rel=1e-9)


def test_reversal_test_is_on_the_semi_implicit_update():
    """v_t+ . v_t- <= 0 with v_t+ = v_t- + h a_t (normal component ignored)."""
    h = 1e-3
    assert slide_reverses(np.array([1e-3, 0, 0]), np.array([-2.0, 0, 5.0]), h)
    assert not slide_reverses(np.array([1e-3, 0, 0]), np.array([-0.5, 0, -5.0]), h)
    assert slide_reverses(np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), h)


def _land_left(sim, q, tau, mu: float, speed: float, load_scale: float):
    """The ASLB in double stance (one step of the simulator gives the right foot its load),
    then the left foot leaves and touches down again descending at ``speed`` [m/s] while the
    right foot and the closures are at rest. Returns (right load [N], impulses [N s],
    right-foot velocity after the impact [m/s], settings)."""
    s = SimSettings(mu=mu)
    contacts = initial_contacts(sim, q)
    step(sim, q, np.zeros(sim.nv), tau, contacts, s)
    contacts["right"].load = load_scale * contacts["right"].load
    load = contacts["right"].load.copy()
    contacts["left"] = FootContact()
    low = copy.copy(sim)
    low.ground_z = sim.ground_z + 1e-9           # the left foot is just at/below the ground
    contacts["right"].anchor[2] = low.ground_z
    _, J_cl, _, J_foot, _ = evaluate_positions(low, q)
    rows = np.vstack([J_cl, J_foot["right"], J_foot["left"]])
    rhs = np.r_[np.zeros(J_cl.shape[0]), np.zeros(3), 0.0, 0.0, -speed]
    v = np.linalg.lstsq(rows, rhs, rcond=None)[0]
    _, _, qs, vs, info = step(low, q, v, tau, contacts, s)
    _, _, _, J_after, _ = evaluate_positions(low, qs)
    return load, info.impulses, J_after["right"] @ vs, contacts, s


@pytest.mark.parametrize("speed", [0.002, 0.05, 0.15])
def test_loaded_standing_foot_stays_stuck_when_the_other_foot_lands(sim, balanced, speed):
    """mu = 0.4, load ratio |f_t|/f_n ~ 0.03: the impact impulse of the standing foot alone is
    outside the cone, but the step's total impulse P + h f is well inside: it keeps sticking
    (zero velocity after the impact) and the landing foot's impulse is compressive."""
    q, tau, _ = balanced
    load, imp, v_right, contacts, s = _land_left(sim, q, tau, 0.4, speed, 1.0)
    assert np.hypot(*load[:2]) < 0.1 * s.mu * load[2]
    P = imp["right"]
    assert np.hypot(*P[:2]) > s.mu * abs(P[2])         # the impulse alone: outside
    total = P + s.h * load
    assert np.hypot(*total[:2]) < 0.5 * s.mu * total[2]
    assert np.abs(v_right).max() < 1e-9
    assert contacts["right"].mode == STICK
    assert imp["left"][2] > 0.0 and contacts["left"].mode != FREE


@pytest.mark.parametrize("load_scale", [0.0, 1e-4])
def test_unloaded_standing_foot_slides_under_an_outside_cone_impulse(sim, balanced, load_scale):
    """The same landing next to a foot that carries no (or a negligible) load: its impulse is
    outside the cone, so the impact resolves it sliding, |P_t| = mu P_n."""
    q, tau, _ = balanced
    _, imp, _, _, s = _land_left(sim, q, tau, 0.4, 0.15, load_scale)
    P = imp["right"]
    assert P[2] > 0.0
    assert np.hypot(*P[:2]) == pytest.approx(s.mu * P[2], rel=1e-9)
