"""The Pinocchio simulator's contacts on a terrain: Coulomb friction on a slope (closed form),
landing on uneven ground."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.engines.terrain import Terrain, parse_terrain
from aslb_coop.simulate.integrator import SimSettings, initial_contacts, step
from aslb_coop.simulate.model import build_sim_model

G = 9.81
HALF = (0.05, 0.04, 0.02)   # box half sizes [m]


def _box():
    """A 2 kg free box with a contact point at each bottom corner."""
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "box")
    hx, hy, hz = HALF
    m.appendBodyToJoint(j, pin.Inertia.FromBox(2.0, 2 * hx, 2 * hy, 2 * hz), pin.SE3.Identity())
    feet = {f"c{k}": (j, pin.SE3(np.eye(3), np.array([sx * hx, sy * hy, -hz])))
            for k, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)])}
    return build_sim_model(m, [], feet, [], 0.0)


def _slide_on_slope(deg: float, mu: float, T: float = 0.3, h: float = 1e-3):
    """The box released at rest on ``slope:deg`` at x = 1 m, its bottom on the plane: its
    velocity [m/s] and displacement [m] down the slope after T, its normal displacement [m],
    the contact modes."""
    sim, t = _box(), Terrain("slope", angle_deg=deg)
    a = math.radians(deg)
    n, down = np.array([-math.sin(a), 0.0, math.cos(a)]), -np.array([math.cos(a), 0.0,
                                                                    math.sin(a)])
    R = pin.utils.rotate("y", -a)              # the box's z along the slope's normal
    q = np.r_[np.array([1.0, 0.0, math.tan(a)]) + HALF[2] * n, pin.Quaternion(R).coeffs()]
    v, x0 = np.zeros(6), q[:3].copy()
    s = SimSettings(h=h, mu=mu, terrain=t)
    contacts = initial_contacts(sim, q, tol=1e-9, terrain=t)
    assert all(c.mode == "stick" for c in contacts.values())
    for _ in range(int(round(T / h))):
        q, v, _, _, _ = step(sim, q, v, np.zeros(6), contacts, s)
    v_world = R @ v[:3]                          # free-flyer velocity is local
    return (float(v_world @ down), float((q[:3] - x0) @ down), float((q[:3] - x0) @ n),
            {c.mode for c in contacts.values()})


@pytest.mark.parametrize("deg,mu", [(10.0, 0.3), (5.0, 0.1), (30.0, 0.7)])
def test_a_box_below_the_friction_angle_stays(deg, mu):
    assert math.tan(math.radians(deg)) < mu
    v, d, dn, _ = _slide_on_slope(deg, mu)   # (its corners' split of the load is not unique)
    assert abs(v) < 1e-9 and abs(d) < 1e-9 and abs(dn) < 1e-9


@pytest.mark.parametrize("deg,mu", [(25.0, 0.3), (10.0, 0.1), (30.0, 0.5)])
def test_a_box_above_the_friction_angle_slides_at_g_sin_minus_mu_cos(deg, mu):
    """To first order in h: the slip direction of the first steps, from a velocity near zero,
    scatters (1.2 % of the velocity at h = 1 ms for 30 deg, mu 0.5; 0.6 % at 0.5 ms)."""
    a, T, h = math.radians(deg), 0.3, 5e-4
    v, d, dn, modes = _slide_on_slope(deg, mu, T, h)
    acc = G * (math.sin(a) - mu * math.cos(a))
    assert modes == {"slide"} and abs(dn) < 1e-6          # on the plane, all corners slide
    assert v == pytest.approx(acc * T, rel=1e-2)
    n = round(T / h)                                      # semi-implicit Euler's distance
    assert d == pytest.approx(acc * h * h * n * (n + 1) / 2, rel=2e-2)


def test_a_point_lands_and_rests_on_rough_ground():
    """A 1 kg point dropped from 5 cm onto rough ground stops at the terrain's height."""
    m = pin.Model()
    j = m.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "ball")
    m.appendBodyToJoint(j, pin.Inertia.FromSphere(1.0, 0.01), pin.SE3.Identity())
    sim = build_sim_model(m, [], {"p": (j, pin.SE3.Identity())}, [], 0.02)
    t = parse_terrain("rough:0.01:4")
    x, y = 0.8, -0.5                                          # a lattice node: level there
    z = 0.02 + float(t.height(x, y))
    q, v = np.r_[x, y, z + 0.05, 0.0, 0.0, 0.0, 1.0], np.zeros(6)
    s = SimSettings(h=1e-3, mu=0.7, terrain=t)
    contacts = initial_contacts(sim, q, terrain=t)
    assert contacts["p"].mode == "free"
    for _ in range(300):
        q, v, _, _, _ = step(sim, q, v, np.zeros(6), contacts, s)
    assert contacts["p"].mode == "stick" and abs(q[2] - z) < 1e-9
    assert np.hypot(q[0] - x, q[1] - y) < 1e-9 and np.abs(v).max() < 1e-9
