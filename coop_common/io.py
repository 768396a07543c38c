"""Output folders written all-or-nothing, and replaced as a whole.

A folder written by :func:`atomic_output_dir` carries a marker file (:data:`MARKER`) listing
the files the toolkit wrote there.  Writing into it again replaces the folder as a whole: the
new content is built in a hidden sibling folder and swapped in by renames, so old and new
outputs never mix.  Files the marker does not list (a user's) are carried over, never deleted.
A non-empty folder without a marker is refused unless ``force`` (then the outputs join it,
replacing same-named files only).  Every file and folder written gets the usual modes
(0666 / 0777 minus the umask).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from coop_common.errors import InputError

#: Marker file of a folder written by the toolkit (JSON: format and the files written).
MARKER = ".coop-output.json"
MARKER_FORMAT = "coop-output/1"


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def normalise_modes(root: str | Path) -> None:
    """Give ``root`` and everything under it mode 0666/0777 minus the umask (mkstemp: 0600)."""
    mask = _umask()
    root = Path(root)
    items = [root, *root.rglob("*")] if root.is_dir() else [root]
    for p in items:
        if p.is_symlink():
            continue
        os.chmod(p, (0o777 if p.is_dir() else 0o666) & ~mask)


def read_marker(out: str | Path) -> set[str] | None:
    """Files (relative paths) the toolkit wrote in ``out``, or None if it did not write it."""
    path = Path(out) / MARKER
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != MARKER_FORMAT:
        return None
    return {str(f) for f in data.get("files", [])}


def _files(root: Path) -> set[str]:
    """Relative paths of the files (and symlinks) under ``root``."""
    return {p.relative_to(root).as_posix() for p in root.rglob("*")
            if p.is_file() or p.is_symlink()}


def user_files(out: str | Path) -> set[str]:
    """Files in ``out`` the toolkit did not write (every file if it has no marker)."""
    out = Path(out)
    if not out.is_dir():
        return set()
    written = read_marker(out) or set()
    return {f for f in _files(out) if f not in written and f != MARKER}


def check_output_dir(out: str | Path, flag: str = "--out", force: bool = False) -> Path:
    """``out`` usable as an output folder, else InputError (one line); call it early.

    Usable: absent, empty, written by the toolkit (marker), or anything when ``force``.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag} '{out}' exists and is not a folder")
    if out.is_dir() and not force and read_marker(out) is None and any(out.iterdir()):
        raise InputError(f"{flag} '{out}' is a non-empty folder this toolkit did not write; "
                         "choose another folder or add --force")
    return out


def check_output_file(path: str | Path, flag: str = "--html") -> Path:
    """``path`` usable as an output file (not a folder, parent creatable), else InputError."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{flag} '{path}' is a folder: cannot write a file there")
    for parent in path.resolve().parents:
        if parent.exists():
            if not parent.is_dir():
                raise InputError(f"{flag} '{path}': cannot write there, '{parent}' is not a folder")
            break
    return path


def _write_marker(root: Path, files: set[str]) -> None:
    (root / MARKER).write_text(json.dumps({"format": MARKER_FORMAT,
                                           "files": sorted(files)}, indent=1) + "\n")


def _move_files(src: Path, dst: Path, files: set[str]) -> None:
    for rel in sorted(files):
        target = dst / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        os.replace(src / rel, target)


def _contains_cwd(out: Path) -> bool:
    try:
        Path.cwd().resolve().relative_to(out.resolve())
    except (ValueError, OSError):
        return False
    return True


@contextmanager
def atomic_output_dir(out: str | Path, force: bool = False) -> Iterator[Path]:
    """Yield a temporary folder; on success it becomes ``out``, else ``out`` stays as it was.

    See the module docstring for what happens to an existing ``out``.
    """
    out = check_output_dir(out, force=force)
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    try:
        yield tmp
        (tmp / MARKER).unlink(missing_ok=True)
        new = _files(tmp)
        marked = out.is_dir() and read_marker(out) is not None
        keep = user_files(out)  # carried over from the old folder
        clash = sorted(keep & new)
        if clash and marked and not force:
            raise InputError(f"--out '{out}': '{clash[0]}' is not a file this toolkit wrote; "
                             "move it or add --force")
        if out.is_dir() and (not marked or _contains_cwd(out)):
            # Outputs join the folder in place (forced, empty, or the working directory).
            _move_files(tmp, out, new)
            if marked:
                old = (read_marker(out) or set()) - new
                for rel in old:
                    (out / rel).unlink(missing_ok=True)
            _write_marker(out, new)
            normalise_modes(out)
            return
        _write_marker(tmp, new)
        normalise_modes(tmp)
        if not out.is_dir():
            os.replace(tmp, out)
            return
        old_dir = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=parent))
        os.replace(out, old_dir / "d")
        try:
            os.replace(tmp, out)
        except OSError:
            os.replace(old_dir / "d", out)
            raise
        _move_files(old_dir / "d", out, keep - new)
        shutil.rmtree(old_dir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@contextmanager
def atomic_output_file(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` only on success."""
    path = check_output_file(path, "output file")
    path.resolve().parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix,
                                dir=path.resolve().parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    normalise_modes(tmp)
    tmp.replace(path)
