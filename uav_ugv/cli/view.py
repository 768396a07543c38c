"""``uav-ugv view dock.npz``: replay a docking run in meshcat."""

from __future__ import annotations

import argparse


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("npz", metavar="dock.npz", help="result of `uav-ugv dock --out DIR`")
    p.add_argument("--html", metavar="FILE",
                   help="write one self-contained page (animation included) instead of serving")
    p.add_argument("--open", action="store_true", help="open the page/URL in a browser")


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from coop_common.meshcat.present import present
    from uav_ugv.views import build_dock_scene, dock_title, load_dock

    z = load_dock(args.npz)
    title = dock_title(z, Path(args.npz))

    def build(scene):
        return build_dock_scene(z, title=title, scene=scene)

    return present(build, title, args.html, args.open, "uav-ugv view")
