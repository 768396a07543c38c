"""The compiled distributed solve against pinocchio.aba (to 1e-10) and the Python reference
solver, on the catalog robots, nested agents and serial chains, serial and on the pool."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.bench.chain import chain_split
from aslb_coop.core.certificate import finite_limits
from aslb_coop.core.distributed import DistributedSolver
from aslb_coop.core.distributed_native import NativeDistributedSolver, time_aba_native
from aslb_coop.core.split import split_model
from aslb_coop.errors import InputError
from aslb_coop.robots.loading import load_model

DATA = Path(__file__).parents[2] / "data"
TOL = 1e-10
NESTED = ["left_hip_roll", "right_hip_roll", "torso_yaw", "shoulder", "left_knee", "elbow"]


def _compare(split, rng, threads=1, trials=4, scale=100.0):
    model = split.model
    data = model.createData()
    native = NativeDistributedSolver(split, threads)
    ref = DistributedSolver(split)
    lo, hi = finite_limits(model)
    for _ in range(trials):
        q = pin.randomConfiguration(model, lo, hi)
        v, tau = rng.normal(size=model.nv), 5.0 * rng.normal(size=model.nv)
        a_ref = pin.aba(model, data, q, v, tau)
        # 1e-10, relative to max |a| / scale when accelerations are large (chains: 1e4 rad/s^2)
        tol = TOL * max(1.0, float(np.max(np.abs(a_ref))) / scale)
        a = native.solve(q, v, tau)
        np.testing.assert_allclose(a, a_ref, atol=tol, rtol=0)
        np.testing.assert_allclose(a, ref.solve(q, v, tau).a, atol=tol, rtol=0)
    return native


@pytest.mark.parametrize("robot", ["bolt", "solo12", "talos", "g1", "panda"])
@pytest.mark.parametrize("threads", [1, 2])
def test_robots_equal_aba(robot, threads, rng):
    native = _compare(split_model(load_model(robot)), rng, threads)
    assert native.threads == threads


def test_nested_agents(rng):
    model = load_model(DATA / "humanoid_small.urdf")
    native = _compare(split_model(model, NESTED), rng, threads=2)
    assert "generic" in native.roles and "leaf" in native.roles


def test_fixed_base_root_with_joints_and_prismatic_cut(rng):
    """panda cut inside the arm (a root agent with joints) and at a prismatic finger."""
    model = load_model("panda")
    native = _compare(split_model(model, ["panda_joint4", "panda_finger_joint1"]), rng, 2)
    assert native.roles[0] == "generic"


@pytest.mark.parametrize("n, k", [(24, 4), (60, 6), (12, 1)])
def test_chains(n, k, rng):
    """Random chain states reach 1e4 rad/s^2; the Python reference errs as much (1e-12 of it)."""
    _compare(chain_split(n, k), rng, threads=2, scale=10.0)


def test_repeated_solves_on_the_pool_are_stable(rng):
    """Many hand-offs to the persistent workers: every result the same."""
    split = split_model(load_model("talos"))
    native = NativeDistributedSolver(split, threads=2)
    q = pin.neutral(split.model)
    v, tau = rng.normal(size=split.model.nv), rng.normal(size=split.model.nv)
    first = native.solve(q, v, tau)
    for _ in range(2000):
        assert np.array_equal(native.solve(q, v, tau), first)
    assert native.time_solve(q, v, tau, 50) > 0.0
    assert time_aba_native(split.model, q, v, tau, 50) > 0.0


def test_bad_input():
    split = split_model(load_model("bolt"))
    with pytest.raises(InputError):
        NativeDistributedSolver(split, threads=0)
    native = NativeDistributedSolver(split)
    with pytest.raises(InputError):
        native.solve(np.zeros(3), np.zeros(3), np.zeros(3))
