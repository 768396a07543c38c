"""Synthetic walk.npz / dock.npz files with the real formats' keys (for the viz tests)."""

from __future__ import annotations

import base64
import json
import re
from pathlib import Path

import numpy as np


def synth_walk(path: Path, K: int = 40, sim: bool = False, fmt: str = "aslb-walk/1") -> Path:
    """A 2 s ASLB 'walk': base forward at 0.1 m/s, feet swinging (IK of the paper's r2, r3)."""
    import pinocchio as pin

    from aslb_coop.robots.aslb.kinematics import inverse_kinematics, tree_configuration
    from aslb_coop.robots.aslb.params import nominal_base_placement

    t = np.linspace(0.0, 2.0, K)
    M0 = nominal_base_placement()
    quat = pin.Quaternion(M0.rotation).coeffs()
    r2, r3 = np.array([0.01, -0.344, 0.063]), np.array([0.045, -0.344, -0.239])
    Q, poses = [], []
    for tk in t:
        bp = np.r_[0.1 * tk, 0.0, M0.translation[2], quat]
        dr = np.array([0.04 * np.sin(2 * np.pi * tk), 0.02 * max(0.0, np.sin(2 * np.pi * tk)), 0])
        Q.append(tree_configuration(bp, inverse_kinematics(r2 + dr, "right"),
                                    inverse_kinematics(r3 - dr, "left")))
        poses.append(bp)
    Q = np.array(Q)
    leg = np.where(np.sin(2 * np.pi * t) >= 0, 2, 3)
    f = np.column_stack([3 * np.sin(2 * np.pi * t), np.full(K, 30.0), np.cos(2 * np.pi * t)])
    d = dict(format=np.array(fmt), t=t, base_pose=np.array(poses), q_tree=Q,
             foot_right=np.zeros((K, 3)), foot_left=np.zeros((K, 3)), contact_leg=leg,
             contact_force=f,
             footholds=np.array([[0.01, -0.344, 0.063], [0.1, -0.344, -0.239],
                                 [0.2, -0.344, 0.063]]))  # F_I = F_B at t = 0
    if sim:
        d["sim_q_tree"] = Q.copy()
        d["sim_t"] = t.copy()
    np.savez(path, **d)
    return path


def synth_dock(path: Path, K: int = 120, switch: float | None = 3.0,
               fmt: str = "uav-ugv-dock/1") -> Path:
    """A 6 s docking in NED: the quad descends from 3 m onto a rover driving north-east."""
    t = np.linspace(0.0, 6.0, K)
    xr = np.zeros((K, 5))
    xr[:, 0], xr[:, 1], xr[:, 2], xr[:, 3] = 0.5 * t, 0.1 * t, 0.2, 0.5
    s = t / t[-1]
    xq = np.zeros((K, 12))
    xq[:, 0] = -3 + (3 + xr[:, 0]) * s
    xq[:, 1] = 2 * (1 - s) + xr[:, 1] * s
    xq[:, 2] = -3 * (1 - s) - 0.2 * s
    xq[:, 6] = 0.1 * np.sin(t)
    xq[:, 8] = 0.5 * s
    dock = np.column_stack([xr[:, 0], xr[:, 1], np.full(K, -0.1)])
    sw = np.nan if switch is None else switch
    mode = np.where(t < (switch if switch is not None else -1), "nmpc", "lmpc")
    np.savez(path, format=np.array(fmt), t=t, quad_state=xq, rover_state=xr, dock_point=dock,
             mode=mode, switch_time=np.array(sw))
    return path


def page_commands(html: str) -> list[dict]:
    """The meshcat commands inlined in an exported page, msgpack-decoded."""
    import umsgpack

    m = re.search(r"var commands = (\[.*?\]);", html, re.S)
    assert m, "no inlined commands in the page"
    return [umsgpack.unpackb(base64.b64decode(c)) for c in json.loads(m.group(1))]


def animation_tracks(cmds: list[dict]) -> dict[str, dict[str, list]]:
    """path -> {track name -> [(frame, value), ...]} of the (single) set_animation command."""
    anims = [c for c in cmds if c["type"] == "set_animation"]
    assert len(anims) == 1
    out: dict[str, dict[str, list]] = {}
    for a in anims[0]["animations"]:
        out[a["path"]] = {tr["name"]: [(k["time"], k["value"]) for k in tr["keys"]]
                          for tr in a["clip"]["tracks"]}
    return out
