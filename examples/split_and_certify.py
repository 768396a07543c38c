"""Split any URDF into agents and certify the cooperative dynamics against Pinocchio's ABA.

Shows: ``aslb_coop.resolve_urdf`` (a robot name or a URDF path), ``aslb_coop.load_robot``,
``aslb_coop.split_model`` (cut at every joint hanging from the root body) and
``aslb_coop.certify`` (random states: coupled QP accelerations and interface wrenches vs
``pinocchio.aba`` / RNEA, max-norm errors against 1e-8).

Run::

    python examples/split_and_certify.py                      # solo12 of example-robot-data
    python examples/split_and_certify.py path/to/robot.urdf [SAMPLES]
"""

from __future__ import annotations

import sys
import warnings

import aslb_coop


def main(argv: list[str]) -> int:
    target = argv[0] if argv else "solo12"  # a name of `aslb-coop robots`, or a URDF path
    samples = int(argv[1]) if len(argv) > 1 else 20
    urdf = aslb_coop.resolve_urdf(target)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # missing meshes: dynamics need no geometry
        robot = aslb_coop.load_robot(urdf)
    split = aslb_coop.split_model(robot.model)
    print(f"{urdf}: lumped nq={split.lumped_nq} nv={split.lumped_nv}, "
          f"{len(split.agents)} agents, {len(split.cuts)} cuts")
    for agent in split.agents:
        root = "free-flyer root" if agent.has_free_flyer_root else "lumped root"
        print(f"  {agent.name:24s} nq={agent.nq:3d} nv={agent.nv:3d} ({root}, "
              f"{len(agent.joints)} joints)")

    cert = aslb_coop.certify(robot.model, samples=samples, seed=0)
    print(f"certificate: {'PASSED' if cert.passed else 'FAILED'} over {cert.samples} states, "
          f"max |a - aba| = {cert.max_accel_error:.2e}, "
          f"max wrench error = {cert.max_wrench_error:.2e} (tolerance {cert.tolerance:g})")
    return 0 if cert.passed else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
