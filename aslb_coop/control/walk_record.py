"""The record of a closed-loop walk as the arrays of walk.npz, and its writer.

:func:`closed_loop_arrays` gives the ``sim_*`` keys of any closed loop (the controller's log,
world frame, z up, the engine's tree coordinates); :func:`robot_walk_arrays` adds what the
page of a profiled robot needs (format :data:`~aslb_coop.views.robot_walk_view.
ROBOT_WALK_FORMAT`: the robot, its feet and cuts, the command and the configuration);
:func:`write_walk_npz` writes them (compressed) to a path or an open binary file.
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import IO

import numpy as np
import pinocchio as pin

from aslb_coop.control.closed_loop_walk import PHASE_CODE, ClosedLoopConfig
from aslb_coop.control.commands import Command
from aslb_coop.control.split_walk_robot import SplitWalkRobot
from aslb_coop.control.walk_result import ClosedLoopResult
from aslb_coop.views.robot_walk_view import ROBOT_WALK_FORMAT
from aslb_coop.wbc.profile import RobotProfile


def touchdown_indices(phase) -> list[int]:
    """Samples where a single support ends in a touchdown (phase code ss -> ds)."""
    ph = np.asarray(phase)
    hit = (ph[:-1] == PHASE_CODE["ss"]) & (ph[1:] == PHASE_CODE["ds"])
    return [int(i) + 1 for i in np.flatnonzero(hit)]


def closed_loop_arrays(res: ClosedLoopResult) -> dict:
    """The ``sim_*`` keys of walk.npz: the controller's log (world frame, z up, tree
    coordinates of urdf/aslb.urdf) plus the keys the open-loop replay writes (forces in F_B)."""
    a = res.arrays
    q, f_world = a["q"], a["force"]
    R = np.array([pin.Quaternion(x[6], x[3], x[4], x[5]).toRotationMatrix() for x in q])
    f_body = np.einsum("kji,kfj->kfi", R, f_world)          # R_WB^T f, per foot
    main = np.argmax(f_world[:, :, 2], axis=1)
    leg_code = np.array([2, 3])[main]
    leg_code[~a["contact"].any(axis=1)] = -1
    out = {f"sim_{k}": np.asarray(v) for k, v in a.items()}
    out.update(
        sim_q_tree=q.copy(), sim_v_tree=a["v"].copy(), sim_base_pose=q[:, :7].copy(),
        sim_torques=np.asarray(a["tau"], float),
        sim_body_velocity=a["v"][:, :3].copy(), sim_contact_forces=f_body,
        sim_contact_force=f_body[np.arange(len(main)), main], sim_contact_leg=leg_code,
        sim_control=np.array("wbc"),
        sim_engine=np.array(res.engine), sim_fell=np.array(bool(res.fell)),
        sim_fall_time=np.array(np.nan if res.fall_time is None else float(res.fall_time)),
        sim_fall_reason=np.array(res.fall_reason), sim_u_ref=np.asarray(res.u_ref, float),
        sim_touchdowns=np.asarray(touchdown_indices(a["phase"]), dtype=int))
    return out


def robot_walk_arrays(res: ClosedLoopResult, config: ClosedLoopConfig, robot: SplitWalkRobot,
                      command: Command, profile: RobotProfile) -> dict:
    """The arrays of walk.npz of a profiled robot's walk ``res`` (run with ``config`` on
    ``robot`` at ``command``): the closed loop's ``sim_*`` keys and what the page needs."""
    cfg = {"command": asdict(command), "gait": asdict(config.gait), "steps": config.steps,
           "noise": config.noise, "seed": config.seed,
           "pushes": [asdict(p) for p in config.pushes], "engine": res.engine,
           "torque_source": profile.torque_source}
    out = closed_loop_arrays(res)
    out.update(
        format=np.array(ROBOT_WALK_FORMAT), robot=np.array(profile.robot),
        robot_name=np.array(profile.name),
        robot_contacts=np.array([f"{c.name}={c.frame}" for c in profile.contacts]),
        robot_cuts=np.array([c.joint for c in robot.robot.split.cuts]),
        sim_command=np.array([command.forward, command.left, command.yaw_rate]),
        sim_torque_limit=np.asarray(res.torque_limit_nm, dtype=float),
        config_json=np.array(json.dumps(cfg)))
    return out


def write_walk_npz(target: str | Path | IO[bytes], arrays: dict) -> None:
    """Write ``arrays`` as a compressed .npz to the path or open binary file ``target``."""
    np.savez_compressed(target, **arrays)


__all__ = ["closed_loop_arrays", "robot_walk_arrays", "touchdown_indices", "write_walk_npz"]
