"""``aslb-coop view ROBOT|walk.npz``: a robot split into agents, or a walk replay, in meshcat."""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("target", metavar="ROBOT|DIR|walk.npz",
                   help="robot name or URDF path (agents view), a folder written by `split` "
                        "(its agents together), or a walk.npz (walk replay)")
    p.add_argument("--cut", action="extend", nargs="+", default=None, metavar="JOINT",
                   help="cut joints (default: every joint hanging from the root body)")
    p.add_argument("--fixed-base", action="store_true", default=None,
                   help="no free-flyer root (default for arms)")
    p.add_argument("--html", metavar="FILE",
                   help="write one self-contained page (animation included) instead of serving")
    p.add_argument("--open", action="store_true", help="open the page/URL in a browser")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from coop_common.meshcat.present import present

    target = str(args.target)
    from aslb_coop.robots.catalog import available_robots

    if Path(target).is_dir() and (target not in {e.name for e in available_robots()}
                                  or "/" in target):
        from aslb_coop.errors import InputError
        from aslb_coop.views.split_view import build_split_view, read_graph

        if args.cut or args.fixed_base:
            raise InputError("--cut and --fixed-base apply to robots, not to a split folder")
        read_graph(target)  # a bad folder fails before a server starts
        title = f"{Path(target).resolve().name}: agents of a split folder"

        def build(scene):
            return build_split_view(target, scene=scene).scene

        return present(build, title, args.html, args.open, "aslb-coop view")
    if target.lower().endswith(".npz"):
        from aslb_coop.errors import InputError
        from aslb_coop.views.walk_data import load_walk
        from aslb_coop.views.walk_view import build_walk_scene, walk_title

        if args.cut:
            raise InputError("--cut applies to robots, not to a walk replay")
        z = load_walk(target)
        title = walk_title(z, target)

        def build(scene):
            return build_walk_scene(z, title=title, scene=scene)

    else:
        from aslb_coop.robots.loading import load_robot
        from aslb_coop.views.agents_view import build_agents_view

        load_robot(target, args.fixed_base)  # bad robot names fail before a server starts

        def build(scene):
            return build_agents_view(target, args.cut, args.fixed_base, scene=scene).scene

        title = (f"{Path(target).stem if target.endswith('.urdf') else target}: "
                 "its cooperative agents, one colour each")
    return present(build, title, args.html, args.open, "aslb-coop view")
