"""meshcat views: recorded scenes equal the meshcat server's, pages are self-contained, colours
follow the split, animation keyframes equal Pinocchio's placements, NED -> z-up is a proper
rotation, bad input is one line + exit 2, the live server binds 127.0.0.1 only."""

from __future__ import annotations

import base64
import re
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from aslb_coop.robots.catalog import resolve_urdf
from aslb_coop.views import agents_view as av
from coop_common.meshcat.page import RecordingWindow, meshcat_js
from coop_common.meshcat.robot_layer import NODE_COLOUR, PALETTE, visual_geometry
from coop_common.meshcat.scene import LOOP_REPETITIONS, LocalServer, Scene
from tests._viz_data import animation_tracks, page_commands, synth_dock, synth_walk
from tests.conftest import CliResult, assert_one_line_error

pytestmark = pytest.mark.filterwarnings("ignore:zmq.eventloop.ioloop is deprecated")


def _R(quat_xyzw) -> np.ndarray:
    return pin.Quaternion(np.asarray(quat_xyzw, float)).normalized().toRotationMatrix()


def _populate(vis, objs) -> None:
    import meshcat.animation as ma

    box, mat = objs
    vis["a/box"].set_object(box, mat)
    vis["a/box"].set_transform(np.diag([1.0, 1.0, 1.0, 1.0]))
    vis["a/gone"].set_object(box, mat)
    vis["a/gone"].delete()
    vis["/Background"].set_property("top_color", [1.0, 0.0, 0.0])
    anim = ma.Animation()
    for i in range(3):
        with anim.at_frame(vis, i) as f:
            T = np.eye(4)
            T[0, 3] = 0.1 * i
            f["a/box"].set_transform(T)
    vis.set_animation(anim, repetitions=7)


def test_recording_equals_meshcat_server_scene():
    """The offline recorder keeps exactly the commands meshcat's own server would export."""
    import contextlib
    import io

    import meshcat
    import meshcat.geometry as mg

    objs = (mg.Box([0.1, 0.2, 0.3]), mg.MeshLambertMaterial(color=0xFF0000))
    rec = meshcat.Visualizer(window=RecordingWindow())
    _populate(rec, objs)
    server = LocalServer.start()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            live = meshcat.Visualizer(zmq_url=server.zmq_url)
        _populate(live, objs)
        html = live.static_html()
    finally:
        server.stop()
    import umsgpack

    def norm(raw: bytes) -> str:  # each set_object wraps a new Mesh with a fresh uuid
        c = umsgpack.unpackb(raw)
        if c["type"] == "set_object":
            c["object"]["object"]["uuid"] = None
        return repr(c)

    theirs = [base64.b64decode(s) for s in re.findall(r"base64,([A-Za-z0-9+/=]+)\"", html)]
    ours = rec.window.commands()
    assert sorted(map(norm, ours)) == sorted(map(norm, theirs)) and len(ours) == 4
    assert umsgpack.unpackb(theirs[0])["type"] == "set_animation"  # meshcat: animation first
    assert umsgpack.unpackb(ours[-1])["type"] == "set_animation"  # ours: animations last


def test_page_is_self_contained_and_animated(tmp_path):
    import meshcat.geometry as mg

    scene = Scene.offline("t")
    _populate(scene.vis, (mg.Box([0.1, 0.1, 0.1]), mg.MeshLambertMaterial(color=0x00FF00)))
    html = scene.save_html(tmp_path / "p.html").read_text()
    assert "<script src" not in html.lower() and "fetch(" not in html.split("<script>")[-1]
    assert meshcat_js()[:2000] in html  # the viewer bundle is inlined
    assert not re.findall(r"(?:src|href)\s*=\s*[\"']https?:", html)
    cmds = page_commands(html)
    assert cmds[-1]["type"] == "set_animation" and cmds[-1]["options"]["play"] is True
    assert (tmp_path / "p.html").stat().st_mode & 0o044  # readable by a browser user


@pytest.fixture(scope="module")
def bolt_view():
    return av.build_agents_view("bolt")


def test_agent_colours_follow_split(bolt_view):
    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_model

    model = load_model("bolt")
    split = split_model(model)
    owner = av.joint_owner(model, split)
    geom, source = visual_geometry(model, None if bolt_view.geometry != "urdf" else
                                   resolve_urdf("bolt"))
    assert source == bolt_view.geometry == "urdf"
    cmds = page_commands(bolt_view.scene.html())
    assert cmds[-1]["options"]["repetitions"] == LOOP_REPETITIONS  # the page loops
    colour_of = {}
    for c in cmds:
        if c["type"] == "set_object" and "/robot/visuals/" in c["path"]:
            colour_of[c["path"].rsplit("/", 1)[-1]] = c["object"]["materials"][0]["color"]
    names = [o.name for o in geom.geometryObjects]
    assert set(names) == set(colour_of)
    for o in geom.geometryObjects:
        assert colour_of[o.name] == PALETTE[owner[o.parentJoint]], o.name
    assert len(bolt_view.agents) == 3 and len({owner[o.parentJoint] for o in
                                               geom.geometryObjects}) == 3
    nodes = [c for c in cmds if c["type"] == "set_object" and "/meshcat/nodes/" in c["path"]]
    assert len(nodes) == len(split.cuts) == 2
    assert {n["object"]["materials"][0]["color"] for n in nodes} == {NODE_COLOUR}
    assert nodes[0]["object"]["materials"][0]["depthTest"] is False  # drawn over the meshes


def test_node_markers_and_keyframes_equal_pinocchio(bolt_view):
    """Keyframe i of every visual = Pinocchio's placement at the sway posture sway(q0, i/fps)."""
    from aslb_coop.core.split import split_model
    from aslb_coop.robots.loading import load_model

    model = load_model("bolt")
    data = model.createData()
    split = split_model(model)
    tracks = animation_tracks(page_commands(bolt_view.scene.html()))
    q0 = av.standing_q(model)
    for i in (0, 17, 53):
        q = av.sway(model, q0, i / av.FPS)
        pin.forwardKinematics(model, data, q)
        for cut in split.cuts:
            c = cut.lumped_joint
            p = (data.oMi[model.parents[c]] * model.jointPlacements[c]).translation
            tr = tracks[f"/meshcat/nodes/node_{cut.parent_node}_{cut.child_node}"]
            assert np.allclose(tr[".position"][i][1], p, atol=1e-6)
            assert np.allclose(p, data.oMi[c].translation, atol=1e-9)  # nodes sit on the cut
        geom, _ = visual_geometry(model, resolve_urdf("bolt"))
        gdata = geom.createData()
        pin.updateGeometryPlacements(model, data, geom, gdata)
        for k in (0, geom.ngeoms - 1):
            tr = tracks[f"/meshcat/robot/visuals/{geom.geometryObjects[k].name}"]
            assert tr[".position"][i][0] == i
            assert np.allclose(tr[".position"][i][1], gdata.oMg[k].translation, atol=1e-6)
            assert np.allclose(_R(tr[".quaternion"][i][1]), gdata.oMg[k].rotation, atol=1e-6)
    assert bolt_view.nodes == [list(a.nodes) for a in split.agents]


def test_primitives_from_model_alone():
    """Without meshes: a capsule from each joint to each child joint, spheres at the CoMs."""
    from aslb_coop.robots.loading import load_model

    model = load_model("solo12")
    geom, source = visual_geometry(model, None)
    assert source == "primitives"
    data = model.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    pin.forwardKinematics(model, data, q)
    gdata = geom.createData()
    pin.updateGeometryPlacements(model, data, geom, gdata)
    targets = {j: [data.oMi[c].translation for c in range(model.njoints)
                   if c > 0 and model.parents[c] == j] for j in range(1, model.njoints)}
    pin.updateFramePlacements(model, data)
    for f, fr in enumerate(model.frames):
        if fr.parentJoint > 0 and fr.type != pin.FrameType.JOINT:
            targets[fr.parentJoint].append(data.oMf[f].translation)
    n_caps = 0
    for k, o in enumerate(geom.geometryObjects):
        if o.name.startswith("link_"):
            j = int(o.name.split("_")[1])
            half = o.geometry.halfLength
            M = gdata.oMg[k]
            a, b = (M.act(np.array([0, 0, s * half])) for s in (-1, 1))
            o_j = data.oMi[j].translation
            if np.linalg.norm(b - o_j) < np.linalg.norm(a - o_j):
                a, b = b, a
            assert np.allclose(a, o_j, atol=1e-9)  # starts at the joint
            assert min(np.linalg.norm(b - t) for t in targets[j]) < 1e-9  # ends at child/frame
            n_caps += 1
        if o.name.startswith("body_"):
            j = int(o.name.split("_")[1])
            assert np.allclose(gdata.oMg[k].translation, data.oMi[j].act(model.inertias[j].lever))
    feet = [f for f in model.frames if f.name.endswith("_FOOT")]
    assert len(feet) == 4
    assert n_caps >= 12


def test_walk_arrows_are_world_contact_forces(tmp_path):
    from aslb_coop.robots.loading import load_model
    from aslb_coop.views.walk_data import load_walk
    from aslb_coop.views.walk_view import _force_scale, build_walk_scene
    from coop_common.meshcat.npz_input import frame_indices

    z = load_walk(synth_walk(tmp_path / "walk.npz"))
    tracks = animation_tracks(page_commands(build_walk_scene(z).html()))
    model = load_model("aslb", False)
    data = model.createData()
    idx, fps = frame_indices(z["t"], 30)
    s = _force_scale(z["contact_force"])
    arrow = tracks["/meshcat/plan_force"]
    for i in (0, len(idx) // 3, len(idx) - 1):
        k = idx[i]
        q = z["q_tree"][k]
        pin.framesForwardKinematics(model, data, q)
        leg = "right" if z["contact_leg"][k] == 2 else "left"
        foot = data.oMf[model.getFrameId(f"{leg}_foot")].translation
        f_world = _R(q[3:7]) @ z["contact_force"][k]
        assert np.allclose(arrow[".position"][i][1], foot, atol=1e-6)
        y_axis = _R(arrow[".quaternion"][i][1])[:, 1]
        assert np.allclose(y_axis, f_world / np.linalg.norm(f_world), atol=1e-6)
        assert np.isclose(arrow[".scale"][i][1][1], s * np.linalg.norm(f_world), rtol=1e-6)
    assert not any(p.startswith("/meshcat/sim/") for p in tracks)
    # footholds: F_I (F_B at t = 0) -> world; the first is the right foot's start, on the ground
    cmds = page_commands(build_walk_scene(z).html())
    discs = [np.array(c["matrix"]).reshape(4, 4).T[:3, 3] for c in cmds
             if c["type"] == "set_transform" and c["path"].startswith("/meshcat/footholds/")]
    pin.framesForwardKinematics(model, data, z["q_tree"][0])
    assert len(discs) == 3
    assert np.allclose(discs[0], data.oMf[model.getFrameId("right_foot")].translation, atol=1e-6)
    assert np.allclose([d[2] for d in discs], 0.0, atol=1e-6)


def _opacities(cmds, prefix):
    return {m.get("opacity") for c in cmds if c["type"] == "set_object"
            and c["path"].startswith(prefix) for m in c["object"].get("materials", [])}


def test_walk_simulation_is_the_main_actor_and_the_plan_a_ghost(tmp_path):
    from aslb_coop.views.walk_data import load_walk
    from aslb_coop.views.walk_view import GHOST_OPACITY, build_walk_scene

    z = load_walk(synth_walk(tmp_path / "walk.npz", sim=True))
    for key in ("sim_q_tree", "sim_t"):  # a simulation that stopped early (e.g. it fell)
        z[key] = z[key][: len(z["t"]) // 2]
    cmds = page_commands(build_walk_scene(z).html())
    tracks = animation_tracks(cmds)
    n_plan = {len(tr[".position"]) for p, tr in tracks.items() if p.startswith("/meshcat/plan/")}
    n_sim = {len(tr[".position"]) for p, tr in tracks.items() if p.startswith("/meshcat/sim/")}
    assert n_plan == n_sim and len(n_plan) == 1  # equal clip lengths: both loop in step
    sim = [p for p in tracks if p.startswith("/meshcat/sim/visuals/")]
    plan = [p for p in tracks if p.startswith("/meshcat/plan/visuals/")]
    assert len(sim) == len(plan) > 0
    assert _opacities(cmds, "/meshcat/sim/visuals/") == {1.0}
    assert _opacities(cmds, "/meshcat/plan/visuals/") == {GHOST_OPACITY}
    # same world frame: neither robot is moved away from its own coordinates
    assert not [c for c in cmds if c["type"] == "set_transform"
                and c["path"] in ("/meshcat/sim", "/meshcat/plan")]
    z["sim_q_tree"][len(z["sim_t"]) // 2:, 0] = np.nan  # diverged: shown up to there, and said
    html = build_walk_scene(z).html()
    assert "simulation not finite after t" in html
    assert "solid robot: the simulation (open-loop replay)" in html
    n_sim2 = {len(tr[".position"]) for p, tr in animation_tracks(page_commands(html)).items()
              if p.startswith("/meshcat/sim/")}
    assert n_sim2 == n_sim  # still in step with the plan (holding the last finite pose)


def test_walk_closed_loop_forces_per_foot_and_touchdowns(tmp_path):
    from aslb_coop.robots.loading import load_model
    from aslb_coop.views.walk_data import load_walk
    from aslb_coop.views.walk_view import _force_scale, build_walk_scene
    from coop_common.meshcat.npz_input import frame_indices

    z = load_walk(synth_walk(tmp_path / "walk.npz", sim=True))
    K = len(z["t"])
    model = load_model("aslb", False)
    data = model.createData()
    legs = ("right", "left")
    F = np.zeros((K, 2, 3))
    F[:, 0] = [1.0, 20.0, 0.5]          # F_B: the right foot always loaded
    F[K // 2:, 1] = [-2.0, 10.0, 0.0]   # the left one from half-way (double support)
    contact = np.zeros((K, 2), bool)
    contact[:, 0] = True
    contact[K // 2:, 1] = True
    feet = np.zeros((K, 2, 3))
    for k in range(K):
        pin.framesForwardKinematics(model, data, z["sim_q_tree"][k])
        feet[k] = [data.oMf[model.getFrameId(f"{leg}_foot")].translation for leg in legs]
    z.update(sim_contact_forces=F, sim_contact=contact, sim_feet=feet,
             sim_touchdowns=np.array([K // 2]), sim_control=np.array("wbc"),
             sim_engine=np.array("mujoco"), sim_fell=np.array(True),
             sim_fall_time=np.array(1.5))
    html = build_walk_scene(z).html()
    cmds = page_commands(html)
    tracks = animation_tracks(cmds)
    idx, _ = frame_indices(z["sim_t"], 30)
    s = _force_scale(F.reshape(-1, 3))
    for i in (0, len(idx) - 1):
        k = idx[i]
        q = z["sim_q_tree"][k]
        for j, leg in enumerate(legs):
            arrow = tracks[f"/meshcat/sim_force/{leg}"]
            length = arrow[".scale"][i][1][1]
            if not contact[k, j]:
                assert length < 1e-3  # hidden (meshcat needs a non-zero scale)
                continue
            f_world = _R(q[3:7]) @ F[k, j]
            assert np.allclose(arrow[".position"][i][1], feet[k, j], atol=1e-6)
            y_axis = _R(arrow[".quaternion"][i][1])[:, 1]
            assert np.allclose(y_axis, f_world / np.linalg.norm(f_world), atol=1e-6)
            assert np.isclose(length, s * np.linalg.norm(f_world), rtol=1e-6)
    assert "/meshcat/plan_force" not in tracks  # the ghost carries no arrows
    discs = [np.array(c["matrix"]).reshape(4, 4).T[:3, 3] for c in cmds
             if c["type"] == "set_transform" and c["path"].startswith("/meshcat/sim_footholds/")]
    assert len(discs) == 1 and np.allclose(discs[0], feet[K // 2, 1])  # the foot that landed
    assert "solid robot: the simulation (wbc, mujoco)" in html
    assert "fell at t = 1.50 s" in html


def test_dock_ned_to_zup(tmp_path):
    from uav_ugv.vehicles.models import rot_zyx
    from uav_ugv.views import FLIP, build_dock_scene, load_dock, pose_up

    z = load_dock(synth_dock(tmp_path / "dock.npz"))
    cmds = page_commands(build_dock_scene(z).html())
    tracks = animation_tracks(cmds)
    quad = tracks["/meshcat/quad"]
    for i in (0, 40, len(quad[".position"]) - 1):
        k = np.searchsorted(z["t"], z["t"][0] + i / 30)
        x = z["quad_state"][k]
        up = quad[".position"][i][1]
        assert np.allclose(up, [x[0], -x[1], -x[2]], atol=1e-6) and up[2] >= -1e-9
        R = _R(quad[".quaternion"][i][1])
        assert np.allclose(R, FLIP @ rot_zyx(x[6:9]), atol=1e-6)
    T = pose_up(np.zeros(3), rot_zyx(np.array([0.3, -0.2, 1.0])))
    assert np.isclose(np.linalg.det(T[:3, :3]), 1.0)
    level = pose_up(np.array([1.0, 2.0, -3.0]), np.eye(3))
    assert np.allclose(level[:3, :3] @ [0, 0, 1], [0, 0, -1])  # body z (down) -> world down
    assert np.allclose(level[:3, :3] @ [1, 0, 0], [1, 0, 0])  # forward stays north = +x
    yawed = pose_up(np.zeros(3), rot_zyx(np.array([0.0, 0.0, np.pi / 2])))  # heading east
    assert np.allclose(yawed[:3, :3] @ [1, 0, 0], FLIP @ [0, 1, 0])
    assert np.allclose(level[:3, 3], [1.0, -2.0, 3.0])
    heads = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in cmds
             if c["type"] == "set_transform" and c["path"].startswith("/meshcat/headings/")}
    T0 = heads["/meshcat/headings/0"]
    u1 = FLIP @ rot_zyx(z["quad_state"][0, 6:9]) @ [1.0, 0.0, 0.0]  # body forward, z-up world
    assert np.allclose(T0[:3, 1] / np.linalg.norm(T0[:3, 1]), u1, atol=1e-9)
    assert np.allclose(T0[:3, 3], FLIP @ z["quad_state"][0, :3])
    k_sw = int(np.searchsorted(z["t"], 3.0))
    sw = [c for c in cmds if c["type"] == "set_transform" and c["path"] == "/meshcat/switch"]
    p_sw = np.array(sw[-1]["matrix"]).reshape(4, 4).T[:3, 3]
    assert np.allclose(p_sw, FLIP @ z["quad_state"][k_sw, :3])
    cmds2 = page_commands(build_dock_scene(load_dock(synth_dock(tmp_path / "d2.npz",
                                                                switch=None))).html())
    assert not [c for c in cmds2 if c["path"] == "/meshcat/switch"]
    paths = [c["path"] for c in cmds2 if c["type"] == "set_object" and "/paths/quad" in c["path"]]
    assert paths == ["/meshcat/paths/quad_lmpc_0"]  # LMPC throughout


def test_dock_phases():
    from uav_ugv.views import lmpc_only, phase_runs

    t = np.arange(6.0)
    assert lmpc_only({"t": t, "mode": np.array([0, 0, 1, 1, 0, 1], np.int8)}).tolist() == [
        False, False, True, True, False, True]
    assert lmpc_only({"t": t, "switch_time": np.array(2.5)}).tolist() == [False] * 3 + [True] * 3
    assert lmpc_only({"t": t, "mode": np.array(["nmpc"] * 2 + ["lmpc"] * 4)}).sum() == 4
    assert phase_runs(np.array([0, 0, 1, 1, 0])) == [(0, 2, False), (2, 4, True), (4, 4, False)]


# ----------------------------------------------------------------------------- CLI


def _inproc(capsys, main, *args) -> CliResult:
    rc = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return CliResult(rc, out, err)


def test_cli_html_pages(tmp_path, aslb_cli, capsys):
    from uav_ugv.__main__ import main as uav_main

    walk = synth_walk(tmp_path / "walk.npz", K=10)
    dock = synth_dock(tmp_path / "dock.npz", K=20)
    r = aslb_cli("view", walk, "--html", tmp_path / "w.html")  # as a user would
    assert r.returncode == 0, r.stderr
    assert str(tmp_path / "w.html") in r.stdout and (tmp_path / "w.html").stat().st_size > 1e5
    r = _inproc(capsys, uav_main, "view", dock, "--html", tmp_path / "d.html")
    assert r.returncode == 0, r.stderr
    assert page_commands((tmp_path / "d.html").read_text())[-1]["type"] == "set_animation"


def test_cli_agents_page_with_cuts(tmp_path, capsys):
    from aslb_coop.__main__ import main

    out = tmp_path / "solo.html"
    r = _inproc(capsys, main, "view", "solo12", "--cut", "FL_HAA", "FL_KFE", "--html", out)
    assert r.returncode == 0, r.stderr
    legend = re.search(r'<div id="legend">(.*?)</div>', out.read_text(), re.S).group(1)
    assert legend.count("agent ") == 3 and "FL_KFE" in legend


@pytest.mark.parametrize("case", ["missing", "older", "wrong_kind", "garbage", "nan", "empty"])
def test_cli_bad_npz(tmp_path, capsys, case):
    from aslb_coop.__main__ import main as aslb_main
    from uav_ugv.__main__ import main as uav_main

    p = tmp_path / "x.npz"
    if case == "older":
        synth_walk(p, K=5, fmt="aslb-walk/0")
    elif case == "wrong_kind":
        synth_dock(p, K=5)
    elif case == "garbage":
        p.write_text("not a zip")
    elif case in ("nan", "empty"):
        synth_walk(p, K=5)
        z = dict(np.load(p))
        z["q_tree"][2, 3] = np.nan
        if case == "empty":
            z = {k: (v if v.ndim == 0 or k == "footholds" else v[:0]) for k, v in z.items()}
        np.savez(p, **z)
    html = tmp_path / "out.html"
    r = _inproc(capsys, aslb_main, "view", p, "--html", html)
    assert_one_line_error(r, 2)
    want = {"missing": "no such file", "older": "regenerate", "wrong_kind": "uav-ugv-dock",
            "garbage": "not a readable", "nan": "nan", "empty": "no samples"}[case]
    assert want in r.stderr.lower()
    assert not html.exists() and not list(tmp_path.glob(".out.html*"))
    if case in ("missing", "garbage"):
        assert_one_line_error(_inproc(capsys, uav_main, "view", p, "--html", html), 2)
    if case == "empty":  # and an empty docking run
        d = synth_dock(tmp_path / "d.npz", K=5)
        zd = {k: (v if v.ndim == 0 else v[:0]) for k, v in dict(np.load(d)).items()}
        np.savez(d, **zd)
        r = _inproc(capsys, uav_main, "view", d, "--html", html)
        assert_one_line_error(r, 2, contains="no samples")
    if case == "wrong_kind":  # and a walk handed to the docking viewer
        w = synth_walk(tmp_path / "w.npz", K=5)
        r = _inproc(capsys, uav_main, "view", w, "--html", html)
        assert_one_line_error(r, 2, contains="aslb-walk/1")


def test_cli_unknown_robot_and_unwritable_page(tmp_path, capsys):
    from aslb_coop.__main__ import main

    assert_one_line_error(_inproc(capsys, main, "view", "bolz", "--html", "/nonexistent/x.html"),
                          2, contains="bolt")
    blocker = tmp_path / "file"
    blocker.write_text("")
    r = _inproc(capsys, main, "view", "aslb", "--html", blocker / "x.html")
    assert_one_line_error(r, 2, contains="cannot write")


def _listeners(port: int) -> list[str]:
    """Local addresses (hex, as in /proc/net/tcp*) listening on ``port``."""
    out = []
    for f in ("/proc/net/tcp", "/proc/net/tcp6"):
        for ln in Path(f).read_text().splitlines()[1:]:
            parts = ln.split()
            addr, st = parts[1], parts[3]
            if st == "0A" and int(addr.rsplit(":", 1)[1], 16) == port:
                out.append(addr.rsplit(":", 1)[0])
    return out


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs Linux /proc/net/tcp")
def test_live_server_local_only_and_ctrl_c(tmp_path):
    dock = synth_dock(tmp_path / "dock.npz", K=10)
    p = subprocess.Popen([sys.executable, "-m", "uav_ugv", "view", str(dock)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = p.stdout.readline()
        url = re.search(r"http://(\S+?):(\d+)/\S*", line)
        assert url and url.group(1) == "127.0.0.1", line
        port = int(url.group(2))
        assert _listeners(port) == ["0100007F"]  # 127.0.0.1 only, no 0.0.0.0 / ::
        assert urllib.request.urlopen(url.group(0), timeout=10).status == 200
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=60)  # generous: shared, loaded machines
    finally:
        if p.poll() is None:
            p.kill()
    assert_one_line_error(CliResult(p.returncode, out, err), 130, contains="uav-ugv view: stopped")
    for _ in range(50):  # the server subprocess goes with it
        if not _listeners(port):
            break
        time.sleep(0.1)
    assert not _listeners(port)
