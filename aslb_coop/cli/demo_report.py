"""``results/index.html`` of ``aslb-coop demo``: every step, its key numbers, pages and plots;
and the short result summary the demo ends with (one line per part)."""

from __future__ import annotations

import html
from collections.abc import Callable
from typing import Any

from aslb_coop.cli.demo_steps import StepResult

TITLES = {
    "certificate": "ASLB split certificate (paper Sec. 4.3-4.5: agents vs lumped dynamics)",
    "agents_page": "ASLB split into its three agents (paper Fig. 5)",
    "walk": "ASLB walk: the plan (paper Sec. 5-6, Fig. 10-15) and the closed-loop controller "
            "in physics",
    "dock_proximity": "Docking scenario 1: proximity, LMPC (paper Sec. 9, Fig. 19-21)",
    "dock_long_range": "Docking scenario 2: long range, NMPC + LMPC (paper Sec. 9, Fig. 22-25)",
}


def _vec(v: Any, scale: float = 1.0, digits: int = 3) -> str:
    return "[" + ", ".join(f"{scale * float(x):.{digits}f}" for x in v) + "]"


def _num(fmt: str) -> Callable[[Any], str]:
    return lambda v: "n/a" if v is None else format(float(v), fmt)


def _agents(v: Any) -> str:
    return ", ".join(f"{k}: {a['name']} (nv = {a.get('nv', '?')})" for k, a in enumerate(v))


def _yes(v: Any) -> str:
    return "yes" if v else "no"


#: key -> (readable name with units, formatter), per step, in display order.
ROWS: dict[str, list[tuple[str, str, Callable[[Any], str]]]] = {
    "certificate": [
        ("passed", "certificate passed (errors below 1e-8)", _yes),
        ("max_accel_error", "max acceleration error, agents vs lumped [m/s², rad/s²]",
         _num(".1e")),
        ("max_wrench_error", "max interface wrench error [N, N m]", _num(".1e")),
        ("lumped_nv", "lumped model: velocity dimension nv", str),
        ("agents", "agents (numbered as in graph.json)", _agents),
    ],
    "walk": [
        ("mean_body_velocity", "plan: mean body velocity u_B (x fwd, y up, z right) [m/s]",
         _vec),
        ("plan_lateral_drift_m", "plan: lateral drift of the body [m]", _num(".3f")),
        ("max_dynamics_residual",
         "plan: residual of the QPs' linearised dynamics rows (M, C, G frozen) [N]", _num(".1e")),
        ("max_friction_violation", "plan: max friction-pyramid violation [N]", _num(".1e")),
        ("engine", "simulation: physics engine", str),
        ("u_ref", "simulation: velocity reference u_ref (x fwd, y up, z right) [m/s]", _vec),
        ("simulated_mean_velocity_world",
         "simulation: mean velocity in F_I, steps 3..end [m/s]", _vec),
        ("steps_completed", "simulation: steps completed", str),
        ("fell", "simulation: robot fell", _yes),
        ("fall_reason", "simulation: reason of the fall", str),
        ("heading_drift_deg", "simulation: heading drift [deg]", _num(".2f")),
        ("lateral_drift_m", "simulation: lateral drift [m]", _num(".3f")),
        ("max_foot_slip_m", "simulation: max foot slip in a stance [mm]",
         lambda v: "n/a" if v is None else f"{1000 * float(v):.1f}"),
        ("max_torque_nm", "simulation: max joint torque [N m] (limit 12)", _num(".2f")),
        ("qp_failures", "simulation: control QP failures", str),
    ],
    "dock": [
        ("docked", "docked", _yes),
        ("dock_time_s", "dock time [s]", _num(".2f")),
        ("switch_time_s", "NMPC -> LMPC switch time [s]",
         lambda v: "never (LMPC only)" if v is None else f"{float(v):.2f}"),
        ("final_position_error", "final position error x, y, z [mm]",
         lambda v: _vec(v, 1000.0, 1)),
        ("min_clearance_m", "min clearance above the rover [mm]",
         lambda v: "n/a" if v is None else f"{1000 * float(v):.1f}"),
        ("max_thrust_n", "max thrust [N] (limit 12 N)", _num(".2f")),
        ("nmpc_solve_ms", "NMPC solve time, median [ms]",
         lambda v: "not run" if not v or not v.get("count") else f"{v['median']:.1f} "
                   f"(x {v['count']})"),
    ],
}

#: figure file name -> caption, in display order.
FIGURES = {
    "fig10_step1_trajectories.png": "Step 1: contact and swing foot trajectories in F_B "
                                    "(paper Fig. 10).",
    "fig11_step1_force.png": "Step 1: contact force of the stance foot, nominal vs optimised "
                             "(paper Fig. 11).",
    "fig12_step2_trajectories.png": "Step 2: foot trajectories (paper Fig. 12).",
    "fig13_step2_force.png": "Step 2: contact force (paper Fig. 13).",
    "fig14_body_velocity.png": "Body velocity u_B against u_B,ref, and the feet's x "
                               "(paper Fig. 14).",
    "fig15_body_position.png": "Body path r_B and the left/right footholds in F_I "
                               "(paper Fig. 15).",
    "plan_vs_simulation.png": "Plan vs closed-loop simulation: velocity, attitude, slip, "
                              "normal forces, torques.",
    "states.png": "Quadcopter states: position, velocity, attitude, body rates "
                  "(paper Fig. 19 / 22).",
    "inputs.png": "Thrust (with its 12 N limit) and torques (paper Fig. 20 / 23).",
    "trajectory.png": "3D paths of the quadcopter and the rover, true aspect (paper Fig. 21).",
    "position_error.png": "Position error to the dock point (paper Fig. 24).",
    "position_error_log.png": "Position error magnitude on a log scale: the mm-level end.",
    "rover.png": "Rover states: position, heading, speed and yaw rate.",
    "nmpc_time.png": "NMPC solve time per trigger, median and the real-time target "
                     "(paper Fig. 25).",
}

PAGES = {
    "aslb_agents.html": "3D: the ASLB and its three agents, one colour each (animated)",
    "walk.html": "3D replay of the walk: the simulated robot, the plan as a faint ghost",
    "dock_proximity.html": "3D replay of the proximity docking",
    "dock_long_range.html": "3D replay of the long-range docking",
}


def _rows(name: str) -> list[tuple[str, str, Callable[[Any], str]]]:
    return ROWS.get("dock" if name.startswith("dock_") else name, [])


def _figure_order(files: list[str]) -> list[str]:
    order = list(FIGURES)

    def key(f: str) -> tuple[int, str]:
        base = f.rsplit("/", 1)[-1]
        return (order.index(base) if base in order else len(order), f)

    return sorted((f for f in files if f.endswith(".png")), key=key)


def _step_html(res: StepResult) -> str:
    status = "ok" if res.ok else f"FAILED (exit {res.returncode})"
    parts = [f'<h2>{html.escape(TITLES.get(res.name, res.name))}</h2>',
             f'<p class="{"ok" if res.ok else "bad"}">{status} in {res.seconds:.1f} s: '
             f"<code>{html.escape(res.command)}</code></p>"]
    if res.error and not res.ok:
        parts.append(f'<p class="bad">{html.escape(res.error)}</p>')
    if res.result:
        rows = [f"<tr><td>{html.escape(label)}</td><td>{html.escape(fmt(res.result[k]))}</td>"
                "</tr>" for k, label, fmt in _rows(res.name) if k in res.result]
        if rows:
            parts.append("<table>" + "".join(rows) + "</table>")
    pages = [f for f in res.files if f.endswith(".html")]
    if pages:
        parts.append("<p>" + "<br>".join(
            f'<a href="{html.escape(f)}">{html.escape(PAGES.get(f, f))}</a> '
            "(opens from disk, no server)" for f in pages) + "</p>")
    for f in _figure_order(res.files):
        cap = FIGURES.get(f.rsplit("/", 1)[-1], f)
        parts.append(f'<figure><a href="{html.escape(f)}"><img src="{html.escape(f)}" '
                     f'alt="{html.escape(cap)}"></a><figcaption>{html.escape(cap)}'
                     "</figcaption></figure>")
    if res.name.startswith("dock_") and any(f.endswith("states.png") for f in res.files) \
            and not any(f.endswith("nmpc_time.png") for f in res.files):
        parts.append("<p>No NMPC-time figure: the NMPC never triggered in this scenario (the "
                     "quadcopter starts within the switch distance, the LMPC alone docks "
                     "it).</p>")
    others = [f for f in res.files if not f.endswith((".png", ".html"))]
    if others:
        parts.append("<p>data: " + ", ".join(
            f'<a href="{html.escape(f)}">{html.escape(f)}</a>' for f in others) + "</p>")
    return "<section>" + "\n".join(parts) + "</section>"


def summary_lines(results: list[StepResult]) -> list[str]:
    """One line per part of the demo: its key result in words and rounded numbers."""
    lines = []
    for r in results:
        d = r.result or {}
        if not r.ok:
            lines.append(f"{r.name}: FAILED (exit {r.returncode})")
        elif r.name == "certificate":
            lines.append(f"certificate: {'passed' if d.get('passed') else 'NOT passed'}, "
                         f"max acceleration error {_num('.1e')(d.get('max_accel_error'))}, "
                         f"max wrench error {_num('.1e')(d.get('max_wrench_error'))}")
        elif r.name == "agents_page":
            lines.append(f"agents page: {', '.join(r.files) or 'written'}")
        elif r.name == "walk":
            u = d.get("mean_body_velocity") or [float("nan")] * 3
            line = f"walk: plan mean u_B,x {float(u[0]):.3f} m/s"
            if "fell" in d:
                us = d.get("simulated_mean_velocity_world") or \
                    d.get("simulated_mean_body_velocity") or [float("nan")] * 3
                ur = d.get("u_ref") or [float("nan")] * 3
                line += (f"; simulated ({d.get('engine', 'pinocchio')}) v_x {float(us[0]):.3f} "
                         f"m/s for u_ref,x {float(ur[0]):.3f}, "
                         + (f"FELL at step {d.get('steps_completed')}" if d["fell"]
                            else "no fall"))
            lines.append(line)
        elif r.name.startswith("dock_"):
            e = d.get("final_position_error") or [float("nan")] * 3
            err = 1000 * sum(float(x) ** 2 for x in e) ** 0.5
            st = d.get("switch_time_s")
            nm = d.get("nmpc_solve_ms") or {}
            line = (f"{r.name.replace('_', ' ').replace('dock', 'docking,')}: "
                    f"{'docked' if d.get('docked') else 'NOT docked'}"
                    + (f" at {d['dock_time_s']:.2f} s" if d.get("dock_time_s") else "")
                    + f", final error {err:.1f} mm, "
                    + ("LMPC only" if st is None else f"switch at {st:.2f} s"))
            if nm.get("count"):
                line += f", NMPC median {nm['median']:.1f} ms"
            lines.append(line)
        else:
            lines.append(f"{r.name}: ok")
    return lines


def index_html(results: list[StepResult], quick: bool, seconds: float) -> str:
    """The whole index page."""
    ok = sum(r.ok for r in results)
    summary = "".join(f"<li>{html.escape(s)}</li>" for s in summary_lines(results))
    head = (f"<h1>aslb-coop demo{' (quick)' if quick else ''}</h1><p>{ok}/{len(results)} steps "
            f"ok in {seconds:.1f} s. Numbers: <a href=\"summary.json\">summary.json</a>.</p>"
            f"<ul>{summary}</ul>")
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
             "img{max-width:480px;border:1px solid #ccc}figure{display:inline-block;margin:4px;"
             "max-width:482px;vertical-align:top}figcaption{font-size:13px}"
             "td{padding:2px 10px;border-bottom:1px solid #eee}.ok{color:#1a7f37}"
             ".bad{color:#c00}code{background:#f4f4f4}")
    body = "\n".join(_step_html(r) for r in results)
    return (f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>aslb-coop demo</title>'
            f"<style>{style}</style></head><body>{head}\n{body}</body></html>\n")
