"""``aslb-coop split ROBOT --out DIR [--cut JOINT ...] [--fixed-base]``: URDFs + graph.json."""

from __future__ import annotations

import argparse


def add_robot_args(p: argparse.ArgumentParser) -> None:
    """ROBOT, --cut, --fixed-base (shared by ``split`` and ``check``)."""
    p.add_argument("robot", metavar="ROBOT",
                   help="robot name (see `aslb-coop robots`) or URDF path")
    p.add_argument("--cut", metavar="JOINT", action="extend", nargs="+", default=None,
                   help="cut joint(s); default: every joint hanging from the root body")
    p.add_argument("--fixed-base", action="store_true", default=None,
                   help="no free-flyer root (default: fixed only for arms such as panda, ur5)")


def load_split(args: argparse.Namespace):
    """(LoadedRobot, CoopSplit) from the shared arguments; mesh warnings are silenced."""
    import warnings

    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import MeshWarning, load_robot

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MeshWarning)
        robot = load_robot(args.robot, args.fixed_base)
    meshes = [w for w in caught if issubclass(w.category, MeshWarning)]
    if meshes:  # one line: dynamics need no geometry
        import sys

        print(f"aslb-coop: warning: {meshes[0].message}", file=sys.stderr)
    return robot, split_model(robot.model, args.cut)


def configure(p: argparse.ArgumentParser) -> None:
    add_robot_args(p)
    p.add_argument("--out", metavar="DIR", required=True,
                   help="output folder (created; a folder it wrote before is replaced)")
    p.add_argument("--mesh-uris", choices=("package", "absolute", "copy"), default="package",
                   help="mesh URIs of the agent URDFs: as in the source (package://, default), "
                        "absolute paths, or copy the meshes into DIR/meshes (self-contained)")
    from coop_common.cli import add_force_argument

    add_force_argument(p)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from aslb_coop.core.export import write_split
    from aslb_coop.errors import InputError
    from coop_common.io import check_output_dir

    out = check_output_dir(Path(args.out), force=args.force)
    if args.robot == "aslb" and not args.cut:  # the paper's three agents, passive joints reduced
        from aslb_coop.robots.aslb.export import write_aslb_split

        try:
            write_aslb_split(out, mesh_uris=args.mesh_uris, force=args.force)
        except OSError as err:
            raise InputError(f"cannot write '{out}': {err.strerror or err}") from None
        print(f"aslb: 3 agents (body nv=6, right_leg nv=9, left_leg nv=9), adjacency (23) -> {out}")
        return 0
    robot, split = load_split(args)
    try:
        write_split(split, out, robot.path, args.mesh_uris, args.force)
    except OSError as err:
        raise InputError(f"cannot write '{out}': {err.strerror or err}") from None
    print(f"{robot.name}: lumped nq={split.lumped_nq} nv={split.lumped_nv}, "
          f"{len(split.agents)} agents, {len(split.cuts)} cuts -> {out}")
    for a in split.agents:
        root = "free-flyer root" if a.has_free_flyer_root else "lumped root"
        print(f"  {a.name:24s} nq={a.nq:3d} nv={a.nv:3d} nodes={a.nodes} ({root}; "
              f"{len(a.joints)} joints, {len(a.bodies)} bodies)")
    return 0
