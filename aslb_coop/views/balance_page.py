"""A self-contained HTML page of a balance run: its metrics and three traces (SVG): the CoM
error [mm], the orientation error [deg] and the largest torque over its limit [%]."""

from __future__ import annotations

import html
import json

import numpy as np


def _svg(t: np.ndarray, y: np.ndarray, label: str, w: int = 720, h: int = 160) -> str:
    if t.size < 2 or not np.all(np.isfinite(y)):
        return f"<p>{html.escape(label)}: no data</p>"
    y0, y1 = float(min(0.0, y.min())), float(max(y.max(), 1e-12))
    xs = (t - t[0]) / max(t[-1] - t[0], 1e-12) * (w - 60) + 50
    ys = h - 20 - (y - y0) / (y1 - y0) * (h - 40)
    step = max(1, t.size // 1500)
    pts = " ".join(f"{x:.1f},{v:.1f}" for x, v in zip(xs[::step], ys[::step], strict=True))
    return (f'<svg width="{w}" height="{h}" style="border:1px solid #ccc">'
            f'<text x="50" y="14" font-size="12">{html.escape(label)} (max {y1:.3g})</text>'
            f'<text x="4" y="{h - 20}" font-size="10">{y0:.3g}</text>'
            f'<text x="4" y="26" font-size="10">{y1:.3g}</text>'
            f'<polyline fill="none" stroke="#1f77b4" stroke-width="1" points="{pts}"/>'
            f'<text x="{w - 60}" y="{h - 4}" font-size="10">t {t[-1]:.2f} s</text></svg>')


def balance_html(res) -> str:
    """The page of a :class:`~aslb_coop.control.balance_metrics.BalanceResult`."""
    a = res.arrays
    t = np.asarray(a.get("t", np.zeros(0)), dtype=float)
    rows = "".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(json.dumps(v))}</td></tr>"
                   for k, v in res.metrics().items() if k != "torque_limit_nm")
    plots = ""
    if t.size:
        err = 1e3 * np.linalg.norm(a["com"] - a["com_ref"], axis=1)
        ratio = 100 * (np.abs(a["tau"]) / np.asarray(res.torque_limit_nm)).max(axis=1)
        plots = "".join([_svg(t, err, "CoM error [mm]"),
                         _svg(t, np.asarray(a["ori_err_deg"], float), "orientation error [deg]"),
                         _svg(t, ratio, "max |tau| / limit [%]")])
    status = (f"fell at t = {res.fall_time:.3f} s: {html.escape(res.fall_reason)}"
              if res.fell else "stood")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>balance {res.robot}"
            f"</title></head><body><h1>{html.escape(res.robot)} balancing in {res.engine}</h1>"
            f"<p>{status}</p>{plots}<table border='1' cellpadding='3'>{rows}</table>"
            "</body></html>\n")


__all__ = ["balance_html"]
