"""Minimal reproduction: the Pinocchio simulator's plastic touchdown impact on a loaded stance foot.

The ASLB stands on its right foot (sticking, on the ground): one simulator step on that foot
alone gives the contact its load f [N]. The left foot then touches the ground descending
vertically at ``s`` [m/s] (no horizontal velocity), closures and the right foot at rest. One
impact is resolved exactly as :func:`aslb_coop.simulate.integrator.step` does (``Jc v+ = 0`` on
the closures and every contact, modes checked on P + h f, ``preload_h = h``). Printed, per
landing speed: the right foot's load, both feet's impulses, the tangential/normal ratio of
each impulse and of the right foot's total P + h f, the right foot's mode after the impact.
The impulse ratios do not depend on ``s``; the right foot's impulse alone leaves the friction
cone, but its load over the step keeps the total inside and the loaded foot stays stuck.

Second, a sliding contact under a tangential load below mu f_n: a 1 kg point mass on the ground
(three prismatic joints), pushed horizontally with P = 0.5 mu m g, started sliding at v0. In
Coulomb friction it stops within v0 / ((mu - 0.5 mu) g) and sticks. The simulator sticks a
sliding contact whose tangential velocity would reverse (or stop) within the step
(:func:`aslb_coop.simulate.integrator.slide_reverses`), and within the step it stops.

Usage: ``python benchmarks/impact_repro.py [--mu 0.4]``.
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

from aslb_coop.control import GaitConfig
from aslb_coop.control.closed_loop_walk import standing_state
from aslb_coop.engines import make_engine
from aslb_coop.simulate.contact import FREE, SLIDE, FootContact, contact_block
from aslb_coop.simulate.integrator import (
    SimSettings,
    cholesky_factor,
    closure_blocks,
    initial_contacts,
    solve_active_set,
    step,
)
from aslb_coop.simulate.model import build_sim_model, evaluate_positions


def landing_velocity(sim, q, speed: float, landing: str = "left") -> np.ndarray:
    """Generalized velocity: the landing foot descends at ``speed``, the rest at rest."""
    _, J_cl, _, J_foot, _ = evaluate_positions(sim, q)
    rows = [J_cl] + [J_foot[leg] for leg in sim.feet]
    rhs = [np.zeros(J_cl.shape[0])] + [np.array([0.0, 0.0, -speed]) if leg == landing
                                        else np.zeros(3) for leg in sim.feet]
    return np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0]


def standing_load(sim, q, mu: float) -> dict:
    """Contacts after one simulator step standing on the right foot alone (left foot FREE),
    joints held by a stiff implicit PD (``pd_gains``): the right contact then carries its
    load ``c.load`` [N], as it does in a walk when the other foot lands."""
    s = SimSettings(mu=mu)
    contacts = initial_contacts(sim, q, tol=1e-4)
    contacts["left"] = FootContact()
    kp, kd = np.zeros(sim.nv), np.zeros(sim.nv)
    kp[sim.act_v], kd[sim.act_v] = 1e4, 1e2
    step(sim, q, np.zeros(sim.nv), np.zeros(sim.nv), contacts, s, pd_gains=(kp, kd))
    return contacts


def impact(sim, q, v, mu: float, landing: str = "left") -> tuple[dict, dict, np.ndarray]:
    """(impulses [N s], modes after the impact, stance load [N]) of one plastic touchdown of
    ``landing``, checked as the simulator's step does (``preload_h = h``)."""
    s = SimSettings(mu=mu)
    contacts = standing_load(sim, q, mu)
    load = contacts["right"].load.copy()
    M, J_cl, err_cl, J_foot, p_foot = evaluate_positions(sim, q)
    contacts[landing] = FootContact()
    contacts[landing].start_stance(p_foot[landing], sim.ground_z)
    cl = closure_blocks(J_cl, None, err_cl, v, s, "vel")
    for b in cl:
        b.gamma = -(b.Jc @ v)

    def rows(leg, c):
        blk = contact_block(leg, c, J_foot[leg], None, p_foot[leg], None, mu, 0.0, 0.0,
                            sim.ground_z, "vel")
        blk.gamma = blk.gamma - blk.Jc @ v
        return blk

    _, imp, _ = solve_active_set(sim, cholesky_factor(M), np.zeros(sim.nv), cl, contacts,
                                 rows, s, preload_h=s.h)
    return imp, {leg: c.mode for leg, c in contacts.items()}, load


def sliding_block(mu: float, v0: float, seconds: float = 1.0) -> tuple[float, int, int]:
    """(displacement [m], steps sliding, steps) of the pushed 1 kg point mass (see above)."""
    m, j = pin.Model(), 0
    for ax in ("PX", "PY", "PZ"):
        j = m.addJoint(j, getattr(pin, f"JointModel{ax}")(), pin.SE3.Identity(),
                       f"slide_{ax[1].lower()}")
    m.appendBodyToJoint(j, pin.Inertia.FromSphere(1.0, 0.01), pin.SE3.Identity())
    sim = build_sim_model(m, [], {"foot": (j, pin.SE3.Identity())}, ["slide_x"], 0.0)
    s = SimSettings(mu=mu)
    q, v = np.zeros(3), np.array([v0, 0.0, 0.0])
    contacts = initial_contacts(sim, q)
    if v0 > 0:
        contacts["foot"].mode, contacts["foot"].fdir = SLIDE, np.array([-1.0, 0.0, 0.0])
    tau = np.array([0.5 * mu * 9.81, 0.0, 0.0])
    n, sliding = int(round(seconds / s.h)), 0
    for _ in range(n):
        q, v, _, _, _ = step(sim, q, v, tau, contacts, s)
        sliding += contacts["foot"].mode == SLIDE
    return float(q[0]), sliding, n


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mu", type=float, default=0.4)
    a = ap.parse_args(argv)
    eng = make_engine("pinocchio", mu=a.mu)
    q, _ = standing_state(eng, GaitConfig())
    sim = eng.sim
    print(f"mu = {a.mu}; stance foot: right (sticking); landing foot: left")
    print("| landing speed [m/s] | right load [N] | left impulse [uN s] | right impulse [uN s] | "
          "left |Pt|/Pn | right |Pt|/Pn | right (P + h f) t/n | right mode after |")
    print("|---|---|---|---|---|---|---|---|")
    for speed in (0.15, 0.05, 0.01, 0.002):
        v = landing_velocity(sim, q, speed)
        imp, modes, load = impact(sim, q, v, a.mu)
        cells = []
        for leg in ("left", "right"):
            p = imp.get(leg, np.zeros(3))
            cells.append("(" + ", ".join(f"{1e6 * x:.1f}" for x in p) + ")")
        ratios = [float(np.hypot(*imp[leg][:2]) / max(abs(imp[leg][2]), 1e-300))
                  if leg in imp and modes[leg] != FREE else float("nan")
                  for leg in ("left", "right")]
        tot = imp.get("right", np.zeros(3)) + SimSettings().h * load
        r_tot = float(np.hypot(*tot[:2]) / max(abs(tot[2]), 1e-300))
        print(f"| {speed} | {load[2]:.1f} | {cells[0]} | {cells[1]} | {ratios[0]:.3f} | "
              f"{ratios[1]:.3f} | {r_tot:.3f} | {modes['right']} |")
    print()
    print(f"1 kg point mass, mu = {a.mu}, pushed with 0.5 mu m g, 1 s of simulation:")
    print("| v0 [mm/s] | Coulomb: stops after [mm] | simulator: displacement [mm] | "
          "steps sliding |")
    print("|---|---|---|---|")
    for v0 in (0.0, 1e-3, 5e-3):
        x, sl, n = sliding_block(a.mu, v0)
        stop = v0**2 / (2 * 0.5 * a.mu * 9.81)
        print(f"| {1e3 * v0:.0f} | {1e3 * stop:.4f} | {1e3 * x:.2f} | {sl}/{n} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
