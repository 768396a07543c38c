"""MuJoCo's height field of a terrain: its surface and resting heights against the terrain."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from aslb_coop.engines.mjcf import MjcfSettings, mjcf_from_model
from aslb_coop.engines.terrain import PAD, parse_terrain

R = 0.01   # sphere radius [m]


def _world(spec: str, bodies: str = "", ground_z: float = 0.0) -> mujoco.MjModel:
    """The ground of ``spec`` written by mjcf_from_model (a model without joints), plus
    ``bodies`` (MJCF) in its worldbody."""
    import pinocchio as pin

    s = MjcfSettings(terrain=parse_terrain(spec), ground_z=ground_z)
    text = mjcf_from_model(pin.Model(), [], [], [], s)
    return mujoco.MjModel.from_xml_string(text.replace("</worldbody>", bodies + "</worldbody>"))


def _surface(m: mujoco.MjModel, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Height of the MuJoCo ground at (x, y): a vertical ray from above."""
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    gid = np.zeros(1, dtype=np.int32)
    out = []
    for xi, yi in zip(x, y, strict=True):
        dist = mujoco.mj_ray(m, d, np.array([xi, yi, 1.0]), np.array([0.0, 0.0, -1.0]), None,
                             1, -1, gid)
        out.append(1.0 - dist)
    return np.array(out)


@pytest.mark.parametrize("spec,tol", [("slope:5:30", 1e-6), ("slope:-5", 1e-6),
                                      ("rough:0.01:3", 2e-4), ("step:-0.02@0.3", 1e-6)])
def test_the_height_field_surface_is_the_terrain(spec, tol, rng):
    t = parse_terrain(spec)
    m = _world(spec, ground_z=0.05)
    assert m.nhfield == 1 and m.geom_type[0] == mujoco.mjtGeom.mjGEOM_HFIELD
    x, y = rng.uniform(-0.8, 2.8, 200), rng.uniform(-1.3, 1.3, 200)
    if spec.startswith("step"):
        keep = np.abs(x - 0.305) > 0.01          # off the edge's ramp (sampled at its nodes)
        x, y = x[keep], y[keep]
    if spec.startswith("slope"):                 # a plane beyond the start pad: exact
        keep = np.hypot(x, y) > PAD[1] + 0.02
        x, y = x[keep], y[keep]
    err = _surface(m, x, y) - (0.05 + t.height(x, y))
    assert np.abs(err).max() < tol
    if spec.startswith("rough"):                 # linear between 1 cm nodes: 2nd-order small
        assert np.sqrt(np.mean(err ** 2)) < 5e-5


def test_flat_is_still_the_plane():
    m = _world("flat")
    assert m.nhfield == 0 and m.geom_type[0] == mujoco.mjtGeom.mjGEOM_PLANE


@pytest.mark.parametrize("spec", ["rough:0.01:5", "slope:5"])
def test_dropped_spheres_rest_at_the_terrain_height(spec):
    """Spheres dropped onto level spots (rough: lattice nodes, the gradient is zero there;
    slope: with friction they stay) rest one radius above the terrain (soft-contact depth
    ~1e-5 m)."""
    t = parse_terrain(spec)
    pts = [(0.5, 0.4), (1.2, -0.3), (2.0, 0.9)] if spec.startswith("rough") else \
        [(0.6, 0.0), (1.5, 0.5)]
    I = 0.4 * 0.05 * R ** 2
    body = "".join(
        f'<body pos="{x} {y} {float(t.height(x, y)) + R + 0.002}"><freejoint/>'
        f'<inertial pos="0 0 0" mass="0.05" diaginertia="{I} {I} {I}"/>'
        f'<geom type="sphere" size="{R}" contype="1" conaffinity="0" '
        f'condim="6" friction="0.7 0.05 0.05"/></body>' for x, y in pts)
    m = _world(spec, body)
    d = mujoco.MjData(m)
    for _ in range(1500):
        mujoco.mj_step(m, d)
    for k, (x, y) in enumerate(pts):
        c = d.qpos[7 * k:7 * k + 3]
        n = t.normal(c[0], c[1])
        rest = float(t.height(c[0], c[1])) + R / n[2]     # centre above a tangent plane
        assert abs(c[2] - rest) < 5e-5 and np.hypot(c[0] - x, c[1] - y) < 2e-3
