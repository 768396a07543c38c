"""The terrain description: heights and normals against closed forms, the spec syntax."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aslb_coop.engines.terrain import (
    EDGE,
    PAD,
    Terrain,
    parse_terrain,
    terrain_height,
    terrain_normal,
)
from aslb_coop.errors import InputError
from tests.conftest import assert_one_line_error


def _fd_normal(t: Terrain, x: np.ndarray, y: np.ndarray, e: float = 1e-6) -> np.ndarray:
    hx = (t.height(x + e, y) - t.height(x - e, y)) / (2 * e)
    hy = (t.height(x, y + e) - t.height(x, y - e)) / (2 * e)
    n = np.stack([-hx, -hy, np.ones_like(hx)], axis=-1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@pytest.mark.parametrize("deg,heading", [(5.0, 0.0), (-5.0, 0.0), (3.0, 90.0), (5.0, 30.0)])
def test_a_slope_is_the_plane_of_its_angle_and_heading_beyond_the_start_pad(deg, heading, rng):
    t = parse_terrain(f"slope:{deg}:{heading}")
    r, phi = rng.uniform(PAD[1], 2.0, 50), rng.uniform(-np.pi, np.pi, 50)
    x, y = r * np.cos(phi), r * np.sin(phi)
    a, psi = math.radians(deg), math.radians(heading)
    assert np.allclose(t.height(x, y), math.tan(a) * (x * math.cos(psi) + y * math.sin(psi)),
                       atol=1e-15)
    n = np.array([-math.sin(a) * math.cos(psi), -math.sin(a) * math.sin(psi), math.cos(a)])
    assert np.allclose(t.normal(x, y), n, atol=1e-14)
    inner = rng.uniform(-1, 1, (20, 2)) * PAD[0] / 1.5          # the flat start pad
    assert np.all(t.height(inner[:, 0], inner[:, 1]) == 0.0)


def test_a_step_changes_the_height_over_its_edge_and_is_level_elsewhere():
    t = parse_terrain("step:-0.02@0.3")
    x = np.array([-1.0, 0.0, 0.299, 0.3 + EDGE / 4, 0.3 + EDGE, 0.5, 2.0])
    assert np.allclose(t.height(x, 0.2), [0, 0, 0, -0.005, -0.02, -0.02, -0.02], atol=1e-15)
    n = t.normal(x, 0.0)
    assert np.allclose(n[[0, 1, 2, 5, 6]], [0.0, 0.0, 1.0])
    slope = -0.02 / EDGE                                        # on the edge's ramp
    assert np.allclose(n[3], np.array([-slope, 0.0, 1.0]) / math.hypot(slope, 1.0))


def test_rough_ground_is_bounded_seeded_smooth_and_level_at_its_lattice_nodes():
    t = parse_terrain("rough:0.01:7")
    g = np.linspace(-2.0, 2.0, 401)
    x, y = np.meshgrid(g, g)
    h = t.height(x, y)
    assert np.abs(h).max() <= 0.01 and np.abs(h).max() > 0.008      # reaches its bound
    assert np.array_equal(h, parse_terrain("rough:0.01:7").height(x, y))
    assert not np.allclose(h, parse_terrain("rough:0.01:8").height(x, y))
    far = np.hypot(x, y) > PAD[1]
    assert 0.004 < h[far].std() < 0.007                # uniform on [-A, A] smoothed: ~A/sqrt(6)
    # correlation length 0.1 m: heights 0.2 m apart are ~uncorrelated, 1 cm apart are not
    near = np.corrcoef(h[:, :-1][far[:, :-1]], h[:, 1:][far[:, :-1]])[0, 1]
    apart = np.corrcoef(h[:, :-20][far[:, :-20]], h[:, 20:][far[:, :-20]])[0, 1]
    assert near > 0.95 and abs(apart) < 0.2
    nodes = np.arange(3, 15) * t.length                      # level at its lattice nodes
    nx, ny = np.meshgrid(nodes, nodes)
    assert np.allclose(t.normal(nx, ny), [0.0, 0.0, 1.0], atol=1e-9)
    hn = t.height(nx, ny)
    assert abs(hn.mean()) < 0.002 and hn.max() > 0.009 and hn.min() < -0.009
    pts = np.random.default_rng(1).uniform(0.3, 1.5, (200, 2))     # C1: normals = gradient
    assert np.allclose(t.normal(pts[:, 0], pts[:, 1]), _fd_normal(t, pts[:, 0], pts[:, 1]),
                       atol=1e-6)


@pytest.mark.parametrize("spec", ["slope:5:45", "rough:0.01:3"])
def test_normals_across_the_start_pad_are_the_gradient(spec, rng):
    t = parse_terrain(spec)
    r, phi = rng.uniform(PAD[0], PAD[1], 100), rng.uniform(-np.pi, np.pi, 100)
    x, y = r * np.cos(phi), r * np.sin(phi)
    assert np.allclose(terrain_normal(t, x, y), _fd_normal(t, x, y), atol=1e-6)
    assert np.allclose(np.linalg.norm(terrain_normal(t, x, y), axis=-1), 1.0)


def test_flat_specs_and_round_trips():
    for spec in ("flat", "", None, "slope:0", "rough:0:1", "step:0@1"):
        t = parse_terrain(spec)
        assert t.flat and np.all(terrain_height(t, [0.3, 1.0], [0.0, 2.0]) == 0.0)
    for spec in ("rough:0.01:3", "rough:0.005:2:0.2", "slope:-5", "slope:5:90",
                 "step:-0.02@0.3"):
        assert parse_terrain(spec).spec() == spec
        assert parse_terrain(parse_terrain(spec).spec()) == parse_terrain(spec)
    r = parse_terrain("rough:0.01")
    assert r.seed is None and r.with_seed(5).seed == 5 and r.with_seed(5).with_seed(6).seed == 5
    with pytest.raises(InputError, match="seed"):
        r.height(1.0, 1.0)


@pytest.mark.parametrize("spec,contains", [
    ("hill", "unknown kind 'hill'"), ("rough", "rough takes"), ("rough:x", "amplitude"),
    ("rough:0.1", "AMP <= 0.05"), ("rough:0.01:1.5", "integer"), ("rough:0.01:-2", ">= 0"),
    ("slope:nan", "angle"), ("slope:45", "+-30"), ("slope:5:1:2", "slope takes"),
    ("step:-0.02", "DZ@D"), ("step:-0.5@1", "+-0.1"), ("step:a@1", "height change"),
    ("flat:3", "no parameters")])
def test_malformed_specs_are_one_line_input_errors(spec, contains):
    with pytest.raises(InputError, match=None) as err:
        parse_terrain(spec)
    assert contains.lower() in str(err.value).lower() and "\n" not in str(err.value)


@pytest.mark.parametrize("cmd", [
    ["walk", "--simulate", "--engine", "mujoco", "--terrain", "slope:x"],
    ["walk", "--robot", "bolt", "--simulate", "--terrain", "hill"],
    ["walk-sweep", "--robot", "bolt", "--terrain", "step:-0.02"]])
def test_bad_terrain_on_the_command_line_exits_2_and_writes_nothing(aslb_cli, tmp_path, cmd):
    out = tmp_path / "o"
    assert_one_line_error(aslb_cli(*cmd, "--out", out), 2, "--terrain")
    assert not out.exists()
