"""What a balance run measures (:class:`BalanceLog`) and its summary (:class:`BalanceResult`).

Measured on the engine's true state, per control tick: the CoM error to its target [m]; the
chest (or base) orientation error [deg]; torques against their limits; per contact the
horizontal slip of the sole centre or foot point from its start [m], the lift of the highest
sole corner (a point foot: of the point) above the ground [m] (tipping), and for a sole the
margin of the measured centre of pressure (the engine's contact points and forces) inside the
rectangle [m] (negative: outside); the QP's failures and the whole control tick [ms].
A push is recovered when the CoM error stays within ``recover_tol`` from ``recover_time``
after its end up to the next push (or the end of the run).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.balance_robot import BalanceRobot, Reference

LOAD_MIN = 1.0  # [N]: a contact carrying less has no centre of pressure


@dataclass
class BalanceLog:
    """Per-tick lists (see the module docstring)."""

    start_points: dict[str, np.ndarray]
    rows: dict[str, list] = field(default_factory=dict)

    support: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    @classmethod
    def start(cls, robot: BalanceRobot, q0: np.ndarray) -> BalanceLog:
        """The contacts' start points, and the ground points of the support polygon [m] (the
        soles' corners, or the feet)."""
        robot.measure(q0, np.zeros(robot.model.nv))
        pts = {c.name: robot.robot.frame(c.name).oMf.translation.copy()
               for c in robot.profile.contacts}
        ground = [_corners(robot.robot.frame(c.name).oMf, c) if c.kind == "surface"
                  else pts[c.name][None, :] for c in robot.profile.contacts]
        return cls(pts, support=np.vstack(ground))

    def put(self, key: str, value) -> None:
        self.rows.setdefault(key, []).append(value)

    def add(self, st, robot: BalanceRobot, ref: Reference, tau: np.ndarray, sol,
            tick_ms: float, engine) -> None:
        c, _ = robot.com()
        R, _ = robot.chest_pose()
        self.put("t", st.t)
        self.put("q", st.q.copy())
        self.put("com", c)
        self.put("com_ref", ref.com.copy())
        self.put("ori_err_deg", float(np.degrees(np.linalg.norm(pin.log3(ref.R @ R.T)))))
        self.put("tau", np.asarray(tau, float).copy())
        self.put("qp_ok", bool(sol.ok))
        self.put("qp_ms", float(sol.solve_ms))
        self.put("tick_ms", tick_ms)
        ground = float(getattr(engine, "ground_z", 0.0))
        slip, lift, margin, cops = [], [], [], []
        pts = engine.contact_points() if hasattr(engine, "contact_points") else []
        for cs in robot.profile.contacts:   # the real sole sizes (the QP's are shrunk)
            fr = robot.robot.frame(cs.name)
            p = fr.oMf.translation
            slip.append(float(np.linalg.norm(p[:2] - self.start_points[cs.name][:2])))
            cop = np.full(3, np.nan)
            if cs.kind == "surface":
                lift.append(float(_corners(fr.oMf, cs)[:, 2].max() - ground))
                mine = [(x, f) for n, x, f in pts if n == cs.name]
                fz = sum(float(f[2]) for _, f in mine)
                if fz > LOAD_MIN:
                    cop = np.sum([x * float(f[2]) for x, f in mine], axis=0) / fz
                    loc = fr.oMf.rotation.T @ (cop - p)
                    margin.append(min(cs.half_length - abs(loc[0]),
                                      cs.half_width - abs(loc[1])))
            else:
                lift.append(float(p[2] - ground))
                cop = p.copy()
            cops.append(cop)
        self.put("slip", slip)
        self.put("lift", lift)
        self.put("cop_margin", min(margin) if margin else np.nan)
        self.put("cop", np.array(cops))
        self.put("force", np.array([st.foot_force[c.name] for c in robot.profile.contacts]))


def _corners(oMf: pin.SE3, cs) -> np.ndarray:
    """(4, 3) world corners [m] of the sole of contact spec ``cs`` at its frame ``oMf``."""
    return np.array([oMf.act(np.array([sx * cs.half_length, sy * cs.half_width, 0.0]))
                     for sx in (-1, 1) for sy in (-1, 1)])


@dataclass
class BalanceResult:
    """A balance run's summary (``metrics()``) and its arrays."""

    robot: str
    engine: str
    duration_s: float
    fell: bool
    fall_time: float | None
    fall_reason: str
    com_error_rms_m: float
    com_error_max_m: float
    orientation_error_rms_deg: float
    orientation_error_max_deg: float
    max_torque_nm: float
    max_torque_ratio: float
    torque_limit_nm: list[float]
    cop_margin_min_m: float | None
    slip_max_m: float
    corner_lift_max_m: float
    qp_failures: int
    control_tick_ms: dict[str, float]
    control_qp_ms: dict[str, float]
    pushes: list[dict]
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def metrics(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k != "arrays"}

    def to_json(self) -> str:
        return json.dumps(self.metrics(), indent=2)


def stats(ms) -> dict[str, float]:
    """Median, p99, max [ms] and count of durations."""
    a = np.asarray(ms, dtype=float)
    if not a.size:
        return {"median": float("nan"), "p99": float("nan"), "max": float("nan"), "count": 0}
    return {"median": float(np.median(a)), "p99": float(np.percentile(a, 99)),
            "max": float(a.max()), "count": int(a.size)}


def push_recovery(t: np.ndarray, err: np.ndarray, pushes, tol: float, wait: float,
                  t_end_run: float) -> list[dict]:
    """Per push: impulse [N s], the time after its end when the CoM error last exceeded
    ``tol`` [s], and whether it was within ``tol`` from ``wait`` [s] after its end on."""
    out = []
    starts = sorted(p.t0 for p in pushes)
    for p in pushes:
        end = p.t0 + p.duration
        nxt = min([s for s in starts if s > p.t0] + [t_end_run])
        win = (t >= end) & (t <= nxt)
        over = t[win & (err > tol)]
        back = float(over.max() - end) if over.size else 0.0
        observed = nxt - end >= wait
        out.append({"force_n": list(p.force), "t0_s": p.t0, "duration_s": p.duration,
                    "impulse_ns": float(np.linalg.norm(p.force) * p.duration),
                    "back_within_tol_after_s": back,
                    "recovered": bool(observed and back <= wait) if observed else None})
    return out


def summarise(log: BalanceLog, cfg, robot: BalanceRobot, engine, reason: str,
              t_fall: float | None) -> BalanceResult:
    arr = {k: np.asarray(v) for k, v in log.rows.items()}
    arr["support"] = log.support
    t = arr.get("t", np.zeros(0))
    err = np.linalg.norm(arr["com"] - arr["com_ref"], axis=1) if t.size else np.zeros(0)
    ori = arr.get("ori_err_deg", np.zeros(0))
    tau = arr.get("tau", np.zeros((0, robot.engine_robot.nu)))
    lim = robot.torque_limit
    ratio = float((np.abs(tau) / lim).max()) if tau.size else 0.0
    margin = arr.get("cop_margin", np.zeros(0))
    finite = margin[np.isfinite(margin)] if margin.size else margin
    has_soles = any(c.kind == "surface" for c in robot.contacts)
    t_end = float(t[-1]) if t.size else 0.0

    def rms(x):
        return float(np.sqrt(np.mean(np.square(x)))) if x.size else float("nan")

    return BalanceResult(
        robot=robot.name, engine=str(engine.name), duration_s=t_end,
        fell=bool(reason), fall_time=t_fall, fall_reason=reason,
        com_error_rms_m=rms(err), com_error_max_m=float(err.max()) if err.size else 0.0,
        orientation_error_rms_deg=rms(ori),
        orientation_error_max_deg=float(ori.max()) if ori.size else 0.0,
        max_torque_nm=float(np.abs(tau).max()) if tau.size else 0.0,
        max_torque_ratio=ratio, torque_limit_nm=[float(x) for x in lim],
        cop_margin_min_m=(float(finite.min()) if finite.size else None) if has_soles else None,
        slip_max_m=float(arr["slip"].max()) if t.size else 0.0,
        corner_lift_max_m=float(arr["lift"].max()) if t.size else 0.0,
        qp_failures=int((~arr["qp_ok"]).sum()) if t.size else 0,
        control_tick_ms=stats(arr.get("tick_ms", [])),
        control_qp_ms=stats(arr.get("qp_ms", [])),
        pushes=push_recovery(t, err, cfg.pushes, cfg.recover_tol, cfg.recover_time,
                             t_end) if t.size else [],
        arrays=arr)


__all__ = ["BalanceLog", "BalanceResult", "push_recovery", "stats", "summarise"]
