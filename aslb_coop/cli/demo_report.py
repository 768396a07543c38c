"""``results/index.html`` of ``aslb-coop demo``: every step, its key numbers, pages and plots."""

from __future__ import annotations

import html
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

KEYS = {
    "certificate": ["passed", "max_accel_error", "max_wrench_error", "lumped_nv", "agents"],
    "walk": ["mean_body_velocity", "max_dynamics_residual", "max_friction_violation",
             "engine", "u_ref", "simulated_mean_velocity_world", "steps_completed", "fell",
             "fall_reason", "heading_drift_deg", "lateral_drift_m", "max_foot_slip_m",
             "max_torque_nm", "qp_failures"],
    "dock_proximity": ["docked", "dock_time_s", "switch_time_s", "final_position_error",
                       "max_thrust_n"],
    "dock_long_range": ["docked", "dock_time_s", "switch_time_s", "final_position_error",
                        "max_thrust_n"],
}


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        if v and isinstance(v[0], dict) and "name" in v[0]:
            return ", ".join(f"{a['name']} (nv {a.get('nv', '?')})" for a in v)
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def _step_html(res: StepResult) -> str:
    status = "ok" if res.ok else f"FAILED (exit {res.returncode})"
    parts = [f'<h2>{html.escape(TITLES.get(res.name, res.name))}</h2>',
             f'<p class="{"ok" if res.ok else "bad"}">{status} in {res.seconds:.1f} s: '
             f"<code>{html.escape(res.command)}</code></p>"]
    if res.error:
        parts.append(f'<p class="bad">{html.escape(res.error)}</p>')
    if res.result:
        rows = [f"<tr><td>{html.escape(k)}</td><td>{html.escape(_fmt(res.result[k]))}</td></tr>"
                for k in KEYS.get(res.name, []) if k in res.result]
        if rows:
            parts.append("<table>" + "".join(rows) + "</table>")
    elif res.stdout_tail:
        parts.append("<pre>" + html.escape("\n".join(res.stdout_tail)) + "</pre>")
    pages = [f for f in res.files if f.endswith(".html")]
    if pages:
        parts.append("<p>3D replay (opens from disk, no server): " + ", ".join(
            f'<a href="{html.escape(f)}">{html.escape(f)}</a>' for f in pages) + "</p>")
    for f in res.files:
        if f.endswith(".png"):
            parts.append(f'<figure><a href="{html.escape(f)}"><img src="{html.escape(f)}" '
                         f'alt="{html.escape(f)}"></a><figcaption>{html.escape(f)}'
                         "</figcaption></figure>")
    others = [f for f in res.files if not f.endswith((".png", ".html"))]
    if others:
        parts.append("<p>data: " + ", ".join(
            f'<a href="{html.escape(f)}">{html.escape(f)}</a>' for f in others) + "</p>")
    return "<section>" + "\n".join(parts) + "</section>"


def index_html(results: list[StepResult], quick: bool, seconds: float) -> str:
    """The whole index page."""
    ok = sum(r.ok for r in results)
    head = (f"<h1>aslb-coop demo{' (quick)' if quick else ''}</h1><p>{ok}/{len(results)} steps "
            f"ok in {seconds:.1f} s. Numbers: <a href=\"summary.json\">summary.json</a>.</p>")
    style = ("body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
             "img{max-width:480px;border:1px solid #ccc}figure{display:inline-block;margin:4px}"
             "td{padding:2px 10px;border-bottom:1px solid #eee}.ok{color:#1a7f37}"
             ".bad{color:#c00}code{background:#f4f4f4}")
    body = "\n".join(_step_html(r) for r in results)
    return (f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>aslb-coop demo</title>'
            f"<style>{style}</style></head><body>{head}\n{body}</body></html>\n")
