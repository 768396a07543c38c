"""Walk the Bolt biped in MuJoCo under the closed-loop controller and write its 3D page.

Shows: ``aslb_coop.make_engine("mujoco", robot=...)`` (the robot's URDF as MJCF, point feet),
the split walking robot and its H-LIP gait, ``aslb_coop.ClosedLoopConfig`` and
``aslb_coop.walk_closed_loop`` (cooperative whole-body QP over the split's agents), then
``aslb_coop.robot_walk_arrays`` / ``write_walk_npz`` / ``export_walk_html``: the walk.npz and
the self-contained meshcat page that ``aslb-coop walk --robot bolt --simulate
--engine mujoco --html PAGE`` writes.

Run (then open the page in a browser)::

    python examples/walk_bolt_mujoco.py [OUT_DIR] [STEPS] [VX]

(defaults: results/example_walk, 8 steps, 0.15 m/s forward).
"""

from __future__ import annotations

import sys
from pathlib import Path

import aslb_coop


def main(argv: list[str]) -> int:
    out = Path(argv[0] if argv else "results/example_walk")
    steps = int(argv[1]) if len(argv) > 1 else 8
    vx = float(argv[2]) if len(argv) > 2 else 0.15
    command = aslb_coop.Command(forward=vx)  # [m/s], heading frame

    # feet, torque limits, contact kind of example-robot-data's Bolt
    profile = aslb_coop.get_profile("bolt")
    engine = aslb_coop.make_engine("mujoco", robot=profile, mu=0.7, h=0.001)
    robot = aslb_coop.SplitWalkRobot(profile)  # body + two legs, split at the hip joints
    gait = aslb_coop.biped_gait(robot, u_ref=command.u_ref, yaw_rate=command.yaw_rate)
    config = aslb_coop.ClosedLoopConfig(steps=steps, gait=gait)
    res = aslb_coop.walk_closed_loop(config, engine, robot)

    v = res.simulated_mean_velocity_heading
    print(f"{res.robot} ({res.engine}): {res.steps_completed}/{steps} steps, fell={res.fell}, "
          f"mean forward velocity {v[0]:.3f} m/s for {command.forward:g}, "
          f"max |tau| {res.max_torque_nm:.2f} N m, QP failures {res.qp_failures}")

    out.mkdir(parents=True, exist_ok=True)
    arrays = aslb_coop.robot_walk_arrays(res, config, robot, command, profile)
    aslb_coop.write_walk_npz(out / "walk.npz", arrays)
    page = aslb_coop.export_walk_html(out / "walk.npz", out / "walk.html")
    print(f"page: {page} (open it in a browser)")
    return 1 if res.fell else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
