"""Output paths and vector flags across the CLIs: one-line errors up front, nothing left behind."""

from __future__ import annotations

import json

import pytest

from tests.conftest import assert_one_line_error


@pytest.mark.parametrize("cli,args", [
    ("uav", ["dock", "--scenario", "proximity"]),
    ("aslb", ["walk", "--steps", "1"]),
    ("aslb", ["bench", "--quick"]),
    ("aslb", ["demo", "--quick"]),
])
def test_out_that_is_a_file_is_refused(aslb_cli, uav_cli, tmp_path, cli, args):
    afile = tmp_path / "afile"
    afile.write_text("x")
    run = uav_cli if cli == "uav" else aslb_cli
    res = run(*args, "--out", afile)
    assert_one_line_error(res, 2, "is not a folder")
    assert afile.read_text() == "x"


@pytest.mark.parametrize("cli,args", [
    ("uav", ["dock", "--scenario", "proximity"]),
    ("aslb", ["walk", "--steps", "1"]),
])
def test_html_that_is_a_folder_is_refused_before_any_output(aslb_cli, uav_cli, tmp_path,
                                                            cli, args):
    out = tmp_path / "out"
    run = uav_cli if cli == "uav" else aslb_cli
    res = run(*args, "--out", out, "--html", tmp_path)
    assert_one_line_error(res, 2, "is a folder")
    assert not out.exists()


def test_negative_vectors_are_values_not_options(uav_cli):
    res = uav_cli("dock", "--quad-start", "-3,2,-1", "--rover-start", "-1,0.5,0",
                  "--duration", "0.2", "--json")
    assert res.returncode in (0, 1), res.stderr  # ran (docked or not), no usage error
    summary = json.loads(res.stdout)
    assert summary["final_position_error"] is not None


def test_unresolvable_meshes_only_warn_on_one_line(aslb_cli, tmp_path):
    from tests.conftest import REPO

    res = aslb_cli("split", REPO / "tests/data/missing_mesh.urdf", "--out", tmp_path / "s")
    assert res.returncode == 0, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "warning" in lines[0] and "mesh" in lines[0]
    assert (tmp_path / "s" / "graph.json").is_file()


def test_simulation_flags_without_simulate_are_refused(aslb_cli, tmp_path):
    res = aslb_cli("walk", "--control", "ff", "--steps", "1", "--out", tmp_path / "w")
    assert_one_line_error(res, 2, "needs --simulate")
    assert not (tmp_path / "w").exists()
