"""Output folders written all-or-nothing."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from coop_common.errors import InputError


def check_output_dir(out: str | Path, flag: str = "--out") -> Path:
    """``out`` usable as an output folder (absent or a folder), else InputError; call it early."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag} '{out}' exists and is not a folder")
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


@contextmanager
def atomic_output_dir(out: str | Path) -> Iterator[Path]:
    """Yield a temporary folder; on success move its files into ``out``, else leave ``out`` as is.

    Files already in ``out`` with other names are kept; files with the same name are replaced.
    """
    out = check_output_dir(out)
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    try:
        yield tmp
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    out.mkdir(parents=True, exist_ok=True)
    for item in tmp.iterdir():
        target = out / item.name
        if target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        elif target.exists():
            target.unlink()
        shutil.move(str(item), str(target))
    shutil.rmtree(tmp, ignore_errors=True)


@contextmanager
def atomic_output_file(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` only on success."""
    path = check_output_file(path, "output file")
    path.resolve().parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix,
                                dir=path.resolve().parent)
    import os

    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(path)
