"""Mesh URIs of exported agent URDFs: kept as ``package://``, made absolute, or copied beside.

``package``: URIs as in the source URDF (relative paths made absolute); needs a ROS-style
resolver wherever the URDF is opened.  ``absolute``: every mesh as an absolute file path (works
on this machine, e.g. in MuJoCo).  ``copy``: every mesh copied into ``meshes/`` of the output
folder and referenced relatively, so the folder is self-contained and can be moved.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from coop_common.packages import erd_root, package_dirs

MESH_URI_MODES = ("package", "absolute", "copy")
MESH_DIR = "meshes"


def search_dirs(source_urdf: Path) -> list[Path]:
    """Folders where ``package://`` URIs of ``source_urdf`` may resolve."""
    dirs = [Path(d) for d in package_dirs(source_urdf)]
    root = erd_root()
    if root is not None:
        dirs.append(root.parent.parent)  # share/: package://example-robot-data/robots/...
    return dirs


def resolve_mesh(filename: str, source_dir: Path, dirs: list[Path]) -> Path | None:
    """The file a mesh URI names (``package://``, ``file://``, relative or absolute), or None."""
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    if filename.startswith("package://"):
        rel = Path(filename[len("package://"):])
        for d in dirs:
            for cand in (d / rel, d / Path(*rel.parts[1:]) if len(rel.parts) > 1 else d / rel):
                if cand.is_file():
                    return cand.resolve()
        return None
    if "://" in filename:
        return None
    p = Path(filename)
    p = p if p.is_absolute() else source_dir / p
    return p.resolve() if p.is_file() else None


class MeshRewriter:
    """Rewrite mesh URIs for one export (``mode`` in :data:`MESH_URI_MODES`).

    ``copy`` copies each distinct mesh once into ``out / meshes`` under a unique file name (the
    source name, suffixed when two sources share it: some importers keep only base names).
    """

    def __init__(self, mode: str, source_urdf: Path | None, out: Path) -> None:
        if mode not in MESH_URI_MODES:
            raise ValueError(f"mesh URI mode must be one of {MESH_URI_MODES}, got '{mode}'")
        self.mode = mode
        self.source_dir = source_urdf.resolve().parent if source_urdf else Path.cwd()
        self.dirs = search_dirs(source_urdf.resolve()) if source_urdf else []
        self.out = out
        self.copied: dict[Path, str] = {}
        self.missing: list[str] = []

    def __call__(self, filename: str) -> str:
        """The URI to write for ``filename`` (unchanged when it does not resolve)."""
        if self.mode == "package":
            if "://" in filename or Path(filename).is_absolute():
                return filename
            return str((self.source_dir / filename).resolve())
        path = resolve_mesh(filename, self.source_dir, self.dirs)
        if path is None:
            self.missing.append(filename)
            return filename
        if self.mode == "absolute":
            return str(path)
        if path not in self.copied:
            taken = set(self.copied.values())
            name, k = path.name, 1
            while f"{MESH_DIR}/{name}" in taken:
                name, k = f"{path.stem}_{k}{path.suffix}", k + 1
            (self.out / MESH_DIR).mkdir(parents=True, exist_ok=True)
            shutil.copyfile(path, self.out / MESH_DIR / name)
            self.copied[path] = f"{MESH_DIR}/{name}"
        return self.copied[path]
