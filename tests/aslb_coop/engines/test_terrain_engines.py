"""Both engines on one terrain: the same ground under the same robot."""

from __future__ import annotations

import numpy as np
import pytest

from aslb_coop.engines.factory import make_engine
from aslb_coop.engines.standing import standing_state, static_torques
from aslb_coop.engines.terrain import parse_terrain


@pytest.mark.parametrize("spec", ["slope:5", "rough:0.01:2", "step:-0.02@0.3"])
def test_a_robot_standing_on_the_start_pad_feels_the_same_ground_in_both_engines(spec):
    """Bolt stands on the terrain's flat start pad: in both engines its feet carry its weight
    and stay put for 0.2 s (the pad is level: the terrain does not move the start)."""
    t = parse_terrain(spec)
    for name in ("mujoco", "pinocchio"):
        eng = make_engine(name, robot="bolt", terrain=t)
        assert eng.terrain == t
        q, v = standing_state("bolt", eng)
        eng.reset(q, v)
        tau = static_torques("bolt", q)
        eng.step(tau, 200)
        st = eng.state()
        weight = sum(f[2] for f in st.foot_force.values())
        assert all(st.contact.values()) and weight > 0
        assert np.linalg.norm(st.q[:3] - q[:3]) < 2e-3, name


def test_flat_terrain_is_the_plane_in_both_engines():
    for name in ("mujoco", "pinocchio"):
        assert make_engine(name, robot="bolt", terrain=parse_terrain("flat")).terrain is None
