"""Impact-aware touchdown velocity, the swing curve's horizontal touchdown velocity, and the
sensitivity sweep's leg-asymmetry hook (both engines)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.control import GaitConfig
from aslb_coop.control.closed_loop_walk import standing_state
from aslb_coop.control.impact import landing_inertia, normal_impulse_velocity
from aslb_coop.control.sensitivity import scale_leg, variants
from aslb_coop.control.swing import swing_reference
from aslb_coop.engines.pinocchio_engine import PinocchioEngine
from aslb_coop.simulate.contact import RowBlock
from aslb_coop.simulate.integrator import cholesky_factor, solve_rows
from aslb_coop.simulate.model import evaluate_positions


def _simulator_impulses(sim, q, v_land):
    """Plastic impact as the simulator resolves it (closures, right foot held, left foot
    landing at v_land): the feet's impulses [N s], from the KKT rows of the integrator."""
    _, J_cl, _, J_foot, _ = evaluate_positions(sim, q)
    rows = np.vstack([J_cl, J_foot["right"], J_foot["left"]])
    rhs = np.r_[np.zeros(J_cl.shape[0] + 3), v_land]
    v = np.linalg.lstsq(rows, rhs, rcond=None)[0]
    M = evaluate_positions(sim, q)[0]
    blocks = [RowBlock(J_cl, J_cl, -J_cl @ v, "_closure")] + [
        RowBlock(J_foot[leg], J_foot[leg], -J_foot[leg] @ v, leg) for leg in ("right", "left")]
    _, lams = solve_rows(cholesky_factor(M), np.zeros(sim.nv), blocks)
    return lams[1], lams[2]


def test_normal_impulse_landing():
    """Landing along the computed velocity makes the simulator's impact impulse normal; a
    vertical landing does not (the leg's inertia coupling)."""
    eng = PinocchioEngine()
    q, _ = standing_state(eng, GaitConfig())
    lam = landing_inertia(eng.sim, q, "left", ("right",))
    assert np.allclose(lam, lam.T, atol=1e-9) and np.all(np.linalg.eigvalsh(lam) > 0)
    _, p_vert = _simulator_impulses(eng.sim, q, np.array([0.0, 0.0, -0.15]))
    assert np.hypot(*p_vert[:2]) / p_vert[2] > 0.1
    v = normal_impulse_velocity(lam, 0.15, 1.0)
    assert v[2] == pytest.approx(-0.15)
    _, p = _simulator_impulses(eng.sim, q, v)
    assert p[2] > 0 and np.hypot(*p[:2]) < 1e-9 + 1e-6 * p[2]
    assert np.allclose(p, -lam @ v, atol=1e-12)
    # clipping keeps the direction of the horizontal part
    vc = normal_impulse_velocity(lam, 0.15, 0.01)
    assert np.hypot(*vc[:2]) == pytest.approx(0.01)
    assert np.allclose(vc[:2] / 0.01, v[:2] / np.hypot(*v[:2]))


def test_swing_touchdown_velocity():
    p0, pf = np.array([0.0, 0.04, 0.0]), np.array([0.05, 0.06, 0.0])
    vh = np.array([-0.04, 0.02])
    T, dt = 0.2, 1e-6
    for t in (0.03, 0.1, 0.19, 0.21):
        p, v, a = swing_reference(t, T, p0, pf, 0.0, 0.035, 0.1, 0.9, vh)
        p2, v2, _ = swing_reference(t + dt, T, p0, pf, 0.0, 0.035, 0.1, 0.9, vh)
        assert np.allclose((p2 - p) / dt, v, atol=1e-4)
        assert np.allclose((v2 - v) / dt, a, atol=2e-2)
    p, v, _ = swing_reference(T, T, p0, pf, 0.0, 0.035, 0.1, 0.9, vh)
    assert np.allclose(p, pf) and np.allclose(v, [*vh, -0.1])


def _total_mass_pin(eng):
    return float(pin.computeTotalMass(eng.sim.model))


@pytest.mark.parametrize("factor", [0.9, 1.1])
def test_scale_leg_pinocchio(factor):
    eng = PinocchioEngine()
    m0 = _total_mass_pin(eng)
    leg = sum(Y.mass for n, Y in zip(eng.sim.model.names, eng.sim.model.inertias, strict=True)
              if n.startswith("right_"))
    scale_leg(eng, "right", factor)
    assert _total_mass_pin(eng) == pytest.approx(m0 + (factor - 1.0) * leg, rel=1e-12)


def test_scale_leg_mujoco_matches_pinocchio():
    pytest.importorskip("mujoco")
    from aslb_coop.engines.mujoco_engine import MujocoEngine

    mj, pe = MujocoEngine(), PinocchioEngine()
    scale_leg(mj, "right", 1.1)
    scale_leg(pe, "right", 1.1)
    assert float(mj.model.body_mass.sum()) == pytest.approx(_total_mass_pin(pe), rel=1e-9)


def test_variants_change_one_knob():
    vs = variants(("pinocchio",), steps=4)
    base = vs[0]
    assert base.knob == "baseline"
    fields = ("mu", "rate", "T_S", "T_D", "margin", "right_leg_scale", "noise")
    for v in vs[1:]:
        changed = [f for f in fields if getattr(v, f) != getattr(base, f)]
        assert len(changed) == 1 and getattr(v, changed[0]) == v.value


def _walk4(engine, **kw):
    from aslb_coop.control import ClosedLoopConfig, walk_closed_loop

    return walk_closed_loop(ClosedLoopConfig(steps=4, gait=GaitConfig(u_ref=(0.1, 0.0, 0.0)),
                                             **kw), engine)


@pytest.mark.slow
def test_low_friction_walk_sticks_pinocchio():
    """mu = 0.4: every stance, as the simulator itself measures it, slips < 2 mm (the
    touchdown happens under double-support torques, on a normal impulse)."""
    eng = PinocchioEngine(mu=0.4)
    res = _walk4(eng)
    assert not res.fell and res.steps_completed == 4 and res.qp_failures == 0
    slips = eng.stance_slips()
    assert len(slips) >= 5 and max(slips) < 0.002


@pytest.mark.slow
def test_forward_push_recovered_pinocchio():
    """5 N forward for 0.1 s in step 3, Pinocchio engine: no fall, and the push acted (the
    CoM's forward speed after it exceeds the unpushed walk's)."""
    from aslb_coop.control import parse_push

    pushed = _walk4(PinocchioEngine(), pushes=(parse_push("5,0,0@1.2+0.1"),))
    ref = _walk4(PinocchioEngine())
    assert not pushed.fell and pushed.steps_completed == 4
    i = np.searchsorted(pushed.arrays["t"], 1.3)
    j = np.searchsorted(ref.arrays["t"], 1.3)
    dx = pushed.arrays["com"][i, 0] - ref.arrays["com"][j, 0]
    assert dx > 0.002
