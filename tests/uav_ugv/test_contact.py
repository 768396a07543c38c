"""Landing gear on the platform: rest, energy loss at impact, stick and Coulomb slip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uav_ugv.landing.touchdown import TouchdownMonitor
from uav_ugv.vehicles.contact import PlatformState, foot_contacts, step_contact
from uav_ugv.vehicles.params import ContactParams, QuadParams

QP = QuadParams.from_urdf()
CP = ContactParams.from_urdf()
H = 1e-3
Z_PAD = -0.1
IDLE = np.zeros(4)


def _static(v=(0.0, 0.0, 0.0), p=(0.0, 0.0, Z_PAD)) -> PlatformState:
    return PlatformState(np.array(p, float), np.eye(3), np.array(v, float), np.zeros(3))


def _energy(x, plat, delta):
    """Kinetic + potential (z down) + stored spring energy [J]."""
    fc = foot_contacts(x, plat, CP, delta)
    spring = 0.5 * CP.k_n * np.sum(np.where(fc.in_contact, fc.depth, 0.0) ** 2)
    w = x[9:12]
    return (0.5 * QP.mass * x[3:6] @ x[3:6] + 0.5 * w @ QP.inertia @ w
            - QP.mass * QP.g * x[2] + spring)


def test_urdf_geometry():
    assert CP.feet.shape == (4, 3) and np.allclose(np.abs(CP.feet[:, :2]), 0.1)
    assert CP.half_size == pytest.approx((0.25, 0.20))


@pytest.mark.slow
def test_dropped_quad_comes_to_rest_and_loses_energy_at_impact():
    x = np.zeros(12)
    x[2] = Z_PAD - 0.05  # 5 cm above the surface, at rest, thrust off
    delta = np.zeros((4, 3))
    plat = _static()
    e0 = _energy(x, plat, delta)
    v_impact = math.sqrt(2 * QP.g * 0.05)
    vz, zs = [], []
    for _ in range(2000):
        x, delta = step_contact(x, delta, IDLE, QP, np.zeros(3), plat, CP, H)
        vz.append(x[5])
        zs.append(x[2])
    vz, zs = np.array(vz), np.array(zs)
    # at rest on the surface, compressed by m g / (4 k_n), level, no drift
    assert np.linalg.norm(x[3:6]) < 1e-6 and np.linalg.norm(x[9:12]) < 1e-6
    assert x[2] - Z_PAD == pytest.approx(QP.mass * QP.g / (4 * CP.k_n), rel=1e-3)
    assert np.allclose(x[[0, 1, 6, 7, 8]], 0.0, atol=1e-9)
    # energy lost: the first rebound leaves far slower than it arrived
    up = np.flatnonzero(vz < 0)
    assert up.size, "the quad must bounce"
    v_rebound = -vz[up[0]:].min()
    ratio = v_rebound / v_impact
    assert 0.0 < ratio < 0.5
    # reference: the same unilateral law on the 1-D heave, integrated by scipy (tight tolerance)
    from scipy.integrate import solve_ivp

    def heave(_t, y):
        d, dd = y[0] - Z_PAD, y[1]
        f = 4 * max(0.0, CP.k_n * d + CP.c_n * dd) if d > 0 else 0.0
        return [y[1], QP.g - f / QP.mass]

    ref = solve_ivp(heave, (0.0, 0.3), [Z_PAD - 0.05, 0.0], max_step=1e-4, rtol=1e-10,
                    atol=1e-12)
    v_ref = -ref.y[1].min()
    # the fixed step meets the contact's onset mid-step: first order in h, converging
    assert v_rebound == pytest.approx(v_ref, rel=0.08)
    x, delta = np.zeros(12), np.zeros((4, 3))
    x[2] = Z_PAD - 0.05
    fine = []
    for _ in range(1200):
        x, delta = step_contact(x, delta, IDLE, QP, np.zeros(3), plat, CP, H / 4)
        fine.append(x[5])
    assert -min(fine) == pytest.approx(v_ref, rel=0.025)
    assert _energy(x, plat, delta) < e0 - 0.9 * QP.mass * QP.g * 0.05


def _rest_on(plat, n=300):
    x = np.zeros(12)
    x[:3] = plat.p + np.array([0.0, 0.0, QP.mass * QP.g / (4 * CP.k_n)])
    x[3:6] = plat.v
    return x, np.zeros((4, 3))


@pytest.mark.parametrize("acc", [0.5, 2.0])
def test_friction_holds_on_a_slowly_accelerating_platform(acc):
    assert acc < CP.mu * QP.g
    t, p0 = 0.0, np.array([0.0, 0.0, Z_PAD])
    x, delta = _rest_on(_static())
    for _ in range(1500):
        # midpoint velocity: the platform moves exactly 0.5 a t^2 at the step ends
        plat = _static(v=[acc * (t + H / 2), 0.0, 0.0], p=p0 + [0.5 * acc * t * t, 0.0, 0.0])
        x, delta = step_contact(x, delta, IDLE, QP, np.zeros(3), plat, CP, H)
        t += H
    rel = x[0] - (0.5 * acc * t * t)
    # sticking: only the bristles' elastic deflection m a / (4 k_t), no sliding
    assert abs(rel) < 5 * QP.mass * acc / (4 * CP.k_t) + 1e-5
    assert abs(x[3] - acc * t) < 1e-3


def test_coulomb_slip_above_the_friction_limit():
    """a > mu g: once sliding, the quad accelerates at exactly mu g (Coulomb), so it lags the
    platform by 0.5 (a - mu g) t^2 plus the short stick phase's lag."""
    acc = 1.5 * CP.mu * QP.g
    t, p0 = 0.0, np.array([0.0, 0.0, Z_PAD])
    x, delta = _rest_on(_static())
    vel = {}
    for i in range(200):  # 0.2 s: the rear feet stay on the plate (lag 8 cm)
        plat = _static(v=[acc * (t + H / 2), 0.0, 0.0], p=p0 + [0.5 * acc * t * t, 0.0, 0.0])
        x, delta = step_contact(x, delta, IDLE, QP, np.zeros(3), plat, CP, H)
        t += H
        vel[i + 1] = x[3]
    assert (vel[200] - vel[100]) / 0.1 == pytest.approx(CP.mu * QP.g, rel=1e-3)
    lag = 0.5 * acc * t * t - x[0]
    assert lag == pytest.approx(0.5 * (acc - CP.mu * QP.g) * t * t, rel=0.05)


def test_no_contact_off_the_plate_and_no_pulling():
    x = np.zeros(12)
    x[:3] = [0.5, 0.0, Z_PAD + 0.001]  # 1 mm deep but beside the plate
    fc = foot_contacts(x, _static(), CP, np.zeros((4, 3)))
    assert not fc.in_contact.any() and np.allclose(fc.f_world, 0)
    x[:3] = [0.0, 0.0, Z_PAD + 0.0001]
    x[5] = -5.0  # leaving fast: the damper would pull, the contact does not
    fc = foot_contacts(x, _static(), CP, np.zeros((4, 3)))
    assert np.all(fc.f_n >= 0) and fc.f_world[2] <= 0


@pytest.mark.slow
def test_monitor_lift_off_undoes_the_docking_and_the_next_contact_is_a_touchdown():
    """Dropped, docked after hold_s at rest; lifted 2 cm clear (thrust 1.3 m g): airborne, the
    docking undone; thrust off: a second touchdown, docked again."""
    mon = TouchdownMonitor(CP)
    plat = _static()
    x = np.zeros(12)
    x[2] = Z_PAD - 0.03
    delta = np.zeros((4, 3))
    t = 0.0

    def run(u, n):
        nonlocal x, delta, t
        for _ in range(n):
            x, delta = step_contact(x, delta, u, QP, np.zeros(3), plat, CP, H)
            t += H
            mon.record(t, H, x, plat, foot_contacts(x, plat, CP, delta))

    run(IDLE, 2000)
    assert mon.docked and len(mon.touchdowns) == 1 and not mon.airborne
    lift = np.array([1.3 * QP.mass * QP.g, 0.0, 0.0, 0.0])
    run(lift, 150)
    assert mon.airborne and not mon.docked and mon.dock_time is None
    assert Z_PAD - x[2] > mon.liftoff_h  # the feet are more than liftoff_h clear
    run(IDLE, 2500)
    assert len(mon.touchdowns) == 2 and mon.touchdown is mon.touchdowns[0]
    assert mon.touchdowns[1].time_s > mon.touchdowns[0].time_s and mon.docked
