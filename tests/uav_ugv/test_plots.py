"""Docking and walking figures: titled, every drawn line in a legend, the NMPC plot only when
the NMPC ran; the plan-vs-simulation figure takes plain arrays."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.figure  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture
def saved(monkeypatch):
    """Every figure saved: (file name, titles, [(line label, has data)] per axes)."""
    got = []
    orig = matplotlib.figure.Figure.savefig

    def spy(self, fname, *a, **k):
        titles = [self._suptitle.get_text() if self._suptitle else ""]
        titles += [ax.get_title() for ax in self.axes]
        lines = []
        for ax in self.axes:
            in_labelled = {id(a) for c in ax.containers if not c.get_label().startswith("_")
                           for a in c.get_children()}  # e.g. a stem plot's marker line
            lines.append([(ln.get_label(), len(ln.get_xdata()) > 0 and id(ln) not in in_labelled)
                          for ln in ax.get_lines()])
        got.append((str(fname).rsplit("/", 1)[-1], titles, lines))
        return orig(self, fname, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", spy)
    return got


@pytest.mark.slow  # a full long-range docking run
def test_dock_figures_titled_and_labelled(tmp_path, saved, uav_cli):
    from uav_ugv.plots import omitted_figures, plot_all
    from uav_ugv.results import read_npz

    res = uav_cli("dock", "--scenario", "long-range", "--no-plots", "--out", tmp_path / "run")
    assert res.returncode == 0, res.stderr
    d = read_npz(tmp_path / "run" / "dock.npz")
    files = [p.name for p in plot_all(d, tmp_path)]
    assert {"rover.png", "position_error_log.png", "nmpc_time.png"} <= set(files)
    for name, titles, lines in saved:
        assert any(t.strip() for t in titles), name
        for ax_lines in lines:
            unlabelled = [lbl for lbl, has in ax_lines if has and lbl.startswith("_")]
            assert not unlabelled, (name, unlabelled)
    inputs = next(x for x in saved if x[0] == "inputs.png")
    labels = [lbl for ax in inputs[2] for lbl, _ in ax]
    assert any("12 N" in lbl for lbl in labels) and any("switch" in lbl for lbl in labels)
    none = dict(d, nmpc_solve_ms=np.zeros(0), nmpc_trigger_t=np.zeros(0),
                switch_time=np.array(np.nan))
    (tmp_path / "b").mkdir()
    assert "nmpc_time.png" not in [p.name for p in plot_all(none, tmp_path / "b")]
    assert omitted_figures(none) and not omitted_figures(d)


def test_plan_vs_sim_from_any_arrays(tmp_path, saved):
    import pinocchio as pin

    from aslb_coop.walking.plan_vs_sim import Track, plan_vs_sim_figure, rpy_deg

    R = pin.rpy.rpyToMatrix(0.1, -0.2, 0.3)
    q = pin.Quaternion(R)
    pose = np.array([[0, 0, 0.3, q.x, q.y, q.z, q.w]])
    np.testing.assert_allclose(rpy_deg(pose)[0], np.degrees([0.1, -0.2, 0.3]), atol=1e-9)
    t = np.linspace(0, 1, 11)
    plan = Track("plan", t, np.zeros((11, 3)), np.tile(pose, (11, 1)), np.ones((11, 2)),
                 None, np.zeros((11, 6)))
    other = Track("new controller", t, np.ones((11, 3)), None, None,
                  np.zeros((11, 2)), None, fall_time=0.5)
    path = plan_vs_sim_figure(plan, [other], tmp_path / "f.png", np.array([0.1, 0, 0]))
    assert path.stat().st_size > 1000
    labels = [lbl for ax in saved[-1][2] for lbl, _ in ax]
    assert "new controller u_B,x" in labels and "u_B,ref,x = 0.1" in labels
    assert "new controller: fall" in labels
