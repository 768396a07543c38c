"""certify(): the split's coupled QP vs lumped ABA/RNEA on random states."""

from __future__ import annotations

import pytest

from aslb_coop.core.certificate import certify, finite_limits
from aslb_coop.core.split import massless_subtrees
from aslb_coop.errors import InputError
from aslb_coop.robots.loading import load_model
from tests.conftest import DATA  # noqa: E402


def test_certify_model_and_path_agree():
    model = load_model(DATA / "biped3.urdf")
    c1 = certify(model, samples=3, seed=7)
    c2 = certify(DATA / "biped3.urdf", samples=3, seed=7)
    assert c1.passed and c2.passed
    assert c1.max_accel_error <= 1e-8 and c1.max_wrench_error <= 1e-8
    assert c1.max_accel_error == c2.max_accel_error  # same seed -> same states
    assert c1.lumped_nv == 12 and [a["nv"] for a in c1.agents] == [6, 9, 9]
    assert c1.cuts == ["left_hip_roll", "right_hip_roll"]
    d = c1.to_dict()
    assert {"max_accel_error", "max_wrench_error", "lumped_nv", "agents", "passed"} <= set(d)


@pytest.mark.parametrize("method", ["proxqp_dense", "kkt_sparse"])
def test_certify_other_methods(method):
    c = certify(DATA / "humanoid_small.urdf", cuts=["torso_yaw", "elbow"], samples=2, method=method)
    assert c.passed and c.method == method


def test_finite_limits_replace_infinite():
    model = load_model(DATA / "humanoid_small.urdf")
    lo, hi = finite_limits(model)
    assert (lo < hi).all() and (hi - lo <= 2 * 3.1416).all()


def test_massless_subtree_is_reported():
    model = load_model(DATA / "massless_finger.urdf")
    assert massless_subtrees(model) == ["finger_joint"]
    assert massless_subtrees(load_model(DATA / "biped3.urdf")) == []
    with pytest.raises(InputError, match="finger_joint"):
        certify(model, samples=1)
    with pytest.raises(InputError, match="samples"):
        certify(DATA / "biped3.urdf", samples=0)
