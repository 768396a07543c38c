"""Where ``package://`` URIs of a URDF resolve: its parent folders and example-robot-data."""

from __future__ import annotations

import site
import sys
import sysconfig
from pathlib import Path


def erd_root() -> Path | None:
    """The installed example-robot-data ``robots/`` folder (any site-packages dir), or None."""
    rel = Path("cmeel.prefix/share/example-robot-data/robots")
    bases = [sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]]
    bases += site.getsitepackages() + [site.getusersitepackages()] + sys.path
    for base in bases:
        if base and (Path(base) / rel).is_dir():
            return Path(base) / rel
    fallback = Path("/opt/openrobots/share/example-robot-data/robots")
    return fallback if fallback.is_dir() else None


def package_dirs(urdf_path: Path) -> list[str]:
    """Folders where ``package://`` mesh URIs of this URDF may resolve."""
    dirs = [str(urdf_path.parent), str(urdf_path.parent.parent),
            str(urdf_path.parent.parent.parent)]
    root = erd_root()
    if root is not None:
        dirs += [str(root), str(root.parent)]
    return dirs
