"""scripts/check_docs.py: quoted numbers compared with their commands' JSON."""

from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import REPO, load_script

cd = load_script("check_docs")


def test_precision_and_paths():
    assert cd.tolerance("2.0e-11") == pytest.approx(0.05e-11)
    assert cd.tolerance("0.055") == pytest.approx(0.0005) and cd.tolerance("12") == 0.5
    assert cd.compare("**0.101 m/s**", 0.1012) and not cd.compare("0.80", 0.66)
    assert cd.compare("-6.8 / +6.3 mm", [-6.84, 6.26])
    assert not cd.compare("-6.8 / +6.3", [-6.9, 6.3])
    assert cd.compare("never (starts inside E_d)", None) and not cd.compare("3.52 s", None)
    obj = {"a": [{"nv": 6}, {"nv": 9}], "e": [0.001, 0.002, -0.003], "x": {"y": 2}}
    assert cd.lookup(obj, "a[*].nv") == [6, 9] and cd.lookup(obj, "x.y") == 2
    assert cd.lookup(obj, "e[0:2]*1000") == pytest.approx([1.0, 2.0])
    assert cd.lookup(obj, "e[2]*1000") == pytest.approx(-3.0) and cd.lookup(obj, "zz") is None


def test_a_stale_number_is_reported_and_a_right_one_is_not(tmp_path):
    """A real command (bolt certificate, 2 samples): the true nv passes, a wrong one and a
    wrong agents list are reported with their line; a malformed annotation exits 2."""
    md = tmp_path / "doc.md"
    cmd = "aslb-coop check {row} --json --samples 2 --seed 0"
    cols = '{"nv": "lumped_nv", "agents": "agents[*].nv"}'
    md.write_text(
        "text\n\n"
        f'<!-- check: {{"cmd": "{cmd}", "cols": {cols}}} -->\n'
        "| robot | nv | agents |\n|---|---|---|\n"
        "| bolt | 12 | 6, 9, 9 |\n| bolt (again) | 13 | 6, 9, 8 |\n")
    report = cd.check_docs([md])
    assert report.checked == 4
    assert sorted(m.where.rsplit(":", 1)[1] for m in report.mismatches) == ["7", "7"]
    assert {m.quoted for m in report.mismatches} == {"13", "6, 9, 8"}
    bad = tmp_path / "bad.md"
    bad.write_text('<!-- check: {"cmd": "aslb-coop check bolt --json"} -->\nno table\n')
    proc = subprocess.run([sys.executable, str(REPO / "scripts/check_docs.py"), str(bad)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_a_script_of_the_repository_is_a_command_too(tmp_path):
    """``python scripts/NAME.py`` runs the repository's script; another python is refused."""
    md = tmp_path / "doc.md"
    cmd = "python scripts/rest_check_mc.py --rule {row} --n 20 --json"
    md.write_text(f'<!-- check: {{"cmd": "{cmd}", "rows": ["current"], '
                  '"cols": {"landings": "n"}} -->\n'
                  "| rule | landings |\n|---|---|\n| current | 20 |\n| current (again) | 21 |\n")
    report = cd.check_docs([md])
    assert report.checked == 2 and [m.quoted for m in report.mismatches] == ["21"]
    md.write_text('<!-- check: {"cmd": "python other.py --json", "cols": {"n": "n"}} -->\n'
                  "| rule | n |\n|---|---|\n| x | 1 |\n")
    with pytest.raises(cd.AnnotationError, match="unknown program"):
        cd.check_docs([md])


@pytest.mark.slow
def test_quick_subset_of_the_docs_matches_head():
    proc = subprocess.run([sys.executable, str(REPO / "scripts/check_docs.py"), "--quick"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "0 differ" in proc.stderr and " 0 numbers" not in proc.stderr
