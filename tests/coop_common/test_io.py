"""Output folders: replaced as a whole when the toolkit wrote them, user files kept, modes."""

from __future__ import annotations

import os
import stat

import pytest

from coop_common.errors import InputError
from coop_common.io import MARKER, atomic_output_dir, atomic_output_file, read_marker


def _write(out, files, force=False):
    with atomic_output_dir(out, force=force) as tmp:
        for rel, text in files.items():
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            (tmp / rel).write_text(text)


def _tree(root):
    return sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file())


def test_second_write_replaces_the_first_as_a_whole(tmp_path):
    out = tmp_path / "o"
    _write(out, {"a.png": "1", "b.png": "1", "sub/c.txt": "1"})
    assert read_marker(out) == {"a.png", "b.png", "sub/c.txt"}
    inode = out.stat().st_ino
    _write(out, {"walk.npz": "2"})
    assert _tree(out) == sorted([MARKER, "walk.npz"])
    assert out.stat().st_ino != inode  # a new folder swapped in, not a merge
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp left


def test_user_files_in_a_toolkit_folder_are_kept(tmp_path):
    out = tmp_path / "o"
    _write(out, {"a.png": "1"})
    (out / "notes.txt").write_text("mine")
    (out / "d").mkdir()
    (out / "d" / "x.txt").write_text("mine too")
    _write(out, {"b.png": "2"})
    assert _tree(out) == sorted([MARKER, "b.png", "notes.txt", "d/x.txt"])
    assert (out / "notes.txt").read_text() == "mine"
    _write(out, {"c.png": "3"})  # still kept, still not listed as ours
    assert (out / "d" / "x.txt").read_text() == "mine too"
    assert read_marker(out) == {"c.png"}


def test_foreign_folder_refused_unless_forced(tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "thesis.tex").write_text("mine")
    with pytest.raises(InputError, match="did not write.*--force"):
        _write(out, {"a.png": "1"})
    assert _tree(out) == ["thesis.tex"]
    _write(out, {"a.png": "1"}, force=True)
    assert _tree(out) == sorted([MARKER, "a.png", "thesis.tex"])
    _write(out, {"b.png": "2"})  # now marked: replaced, the user's file carried over
    assert _tree(out) == sorted([MARKER, "b.png", "thesis.tex"])


def test_failure_leaves_the_old_folder(tmp_path):
    out = tmp_path / "o"
    _write(out, {"a.png": "1"})
    with pytest.raises(RuntimeError):
        with atomic_output_dir(out) as tmp:
            (tmp / "b.png").write_text("2")
            raise RuntimeError("boom")
    assert _tree(out) == sorted([MARKER, "a.png"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o"]


def test_modes_are_consistent(tmp_path):
    mask = os.umask(0o022)
    os.umask(mask)
    out = tmp_path / "o"
    with atomic_output_dir(out) as tmp:
        with atomic_output_file(tmp / "walk.npz") as f:  # mkstemp would give 0600
            f.write_bytes(b"x")
        (tmp / "a.png").write_text("1")
    modes = {p.name: stat.S_IMODE(p.stat().st_mode) for p in out.iterdir()}
    assert set(modes.values()) == {0o666 & ~mask}, modes
    assert stat.S_IMODE(out.stat().st_mode) == 0o777 & ~mask
