"""``aslb-coop split`` / ``aslb-coop check``: outputs, certificates, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from aslb_coop.__main__ import main
from tests.conftest import (
    DATA,  # noqa: E402
    assert_one_line_error,
)

EQ23 = [[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0]]


def test_split_writes_urdfs_and_graph(aslb_cli, tmp_path):
    out = tmp_path / "bip"
    res = aslb_cli("split", DATA / "biped3.urdf", "--out", out)
    assert res.returncode == 0, res.stderr
    g = json.loads((out / "graph.json").read_text())
    assert g["adjacency"] == EQ23
    assert np.allclose(g["laplacian"], np.eye(4) - np.array(EQ23))
    assert [a["nv"] for a in g["agents"]] == [6, 9, 9]
    for a in g["agents"]:
        assert (out / a["urdf"]).is_file()
    assert {(e["from"], e["to"]) for e in g["edges"]} == {(2, 0), (0, 2), (3, 1), (1, 3)}


def test_check_json_certificate(aslb_cli):
    res = aslb_cli("check", DATA / "humanoid_small.urdf", "--cut", "torso_yaw", "shoulder",
                   "--cut", "left_knee", "--samples", "4", "--seed", "3", "--json")
    assert res.returncode == 0, res.stderr
    cert = json.loads(res.stdout)
    assert cert["max_accel_error"] <= 1e-8 and cert["max_wrench_error"] <= 1e-8
    assert cert["lumped_nv"] == 17 and cert["passed"] is True
    # root: free flyer + 5 leg joints; shank: knee; torso: yaw + wheel; arm: 3 joints
    assert [a["nv"] for a in cert["agents"]] == [6 + 5, 6 + 1, 6 + 2, 6 + 3]
    assert cert["samples"] == 4 and cert["seed"] == 3


def test_bad_cut_is_one_line(aslb_cli):
    res = aslb_cli("check", DATA / "biped3.urdf", "--cut", "left_hip_rol")
    assert_one_line_error(res, 2, contains="left_hip_roll")


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    cap = capsys.readouterr()
    return code, cap.out, cap.err


def test_fixed_base_default_for_arms(capsys):
    code, out, _ = _run(capsys, "check", "ur5", "--samples", "2", "--json")
    cert = json.loads(out)
    assert code == 0 and cert["agents"][0]["nv"] == 0 and cert["lumped_nv"] == 6
    code, out, _ = _run(capsys, "check", DATA / "biped3.urdf", "--fixed-base", "--samples", "2",
                        "--json")
    assert code == 0 and json.loads(out)["lumped_nv"] == 6


@pytest.mark.parametrize(
    "argv,contains",
    [
        (("check", DATA / "loop.urdf"), "two parents"),
        (("check", DATA / "malformed.urdf"), "malformed"),
        (("check", DATA / "no_links.urdf"), "no <link>"),
        (("check", DATA / "nope.urdf"), "missing file"),
        (("check", "robot_that_is_not"), "unknown robot"),
        (("check", DATA / "biped3.urdf", "--samples", "0"), "samples"),
        (("check", DATA / "biped3.urdf", "--cut", "root_joint"), "root"),
        (("check", DATA / "biped3.urdf", "--cut", "left_ankle"), "fixed joint"),
        (("split", DATA / "biped3.urdf", "--out", DATA / "biped3.urdf"), "not a folder"),
        (("check", DATA / "rigid.urdf", "--fixed-base"), "no degree of freedom"),
        (("check", DATA / "massless_finger.urdf"), "singular mass matrix"),
    ],
)
def test_bad_inputs_exit_2(capsys, argv, contains):
    code, _, err = _run(capsys, *argv)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and contains in lines[0], err


def test_failed_split_leaves_no_output(capsys, tmp_path):
    out = tmp_path / "never"
    code, _, _ = _run(capsys, "split", DATA / "biped3.urdf", "--out", out, "--cut", "nope")
    assert code == 2 and not out.exists() and list(tmp_path.iterdir()) == []


def test_check_exit_1_when_errors_exceed_tolerance(capsys, monkeypatch):
    import aslb_coop.core.certificate as cert_mod

    real = cert_mod.certify

    def strict(*args, **kw):
        c = real(*args, **kw)
        c.max_accel_error = 1e-3  # as if the split were wrong
        c.passed = False
        return c

    monkeypatch.setattr(cert_mod, "certify", strict)
    code, out, _ = _run(capsys, "check", DATA / "biped3.urdf", "--samples", "1")
    assert code == 1 and out.startswith("FAIL")
