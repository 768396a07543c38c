"""The outcome of a closed-loop walk (:class:`ClosedLoopResult`) and its metrics, measured
on the engine's own (true) state over steps 3..end (from the touchdown that ends step 2 to the
last touchdown); velocities in the heading frame (x forward, y left) follow the commanded
yaw rate."""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from aslb_coop.control.heading import reference_path, yaw_of


@dataclass
class ClosedLoopResult:
    """Outcome of one closed-loop walk (see :meth:`to_json` for the metrics); ``terrain``:
    the engine's ground (:meth:`aslb_coop.engines.terrain.Terrain.spec`)."""

    engine: str
    u_ref: tuple[float, float, float]
    steps_completed: int
    fell: bool
    fall_reason: str
    fall_time: float | None
    simulated_mean_velocity_world: list[float]
    heading_drift_deg: float
    lateral_drift_m: float
    max_foot_slip_m: float
    min_foot_separation_m: float
    max_torque_nm: float
    qp_failures: int
    planner_slack_max: float
    control_qp_ms: dict[str, float]
    duration_s: float
    velocity_error_m_s: float
    velocity_error_rms: float = float("nan")
    robot: str = "aslb"
    yaw_rate_ref: float = 0.0
    simulated_mean_velocity_heading: list[float] = field(default_factory=lambda: [0.0, 0.0])
    simulated_mean_yaw_rate: float = 0.0
    torque_limit_nm: list[float] = field(default_factory=list)
    control_tick_ms: dict[str, float] = field(default_factory=dict)
    control_terms_ms: dict[str, float] = field(default_factory=dict)
    sensors: str = "ideal"
    estimator: dict[str, float] = field(default_factory=dict)
    terrain: str = "flat"
    arrays: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def metrics(self) -> dict:
        d = {k: v for k, v in self.__dict__.items() if k != "arrays"}
        d["u_ref"] = list(self.u_ref)
        return d

    def to_json(self) -> str:
        return json.dumps(self.metrics(), indent=2)


def duration_stats(ms: list[float]) -> dict[str, float]:
    """Median, p99, max [ms] and count of a list of durations."""
    a = np.asarray(ms, dtype=float)
    if not a.size:
        return {"median": float("nan"), "p99": float("nan"), "max": float("nan"), "count": 0}
    return {"median": float(np.median(a)), "p99": float(np.percentile(a, 99)),
            "max": float(a.max()), "count": int(a.size)}


def cycle_velocity_rms(t, com, q, td, u) -> float:
    """RMS [m/s] over gait cycles (two steps: the sway cancels) of the CoM velocity error
    against the command u (forward, left) in the heading frame at each cycle's start."""
    idx = [int(np.searchsorted(t, x)) for x in td]
    errs = []
    for i, j in zip(idx[:-2:2], idx[2::2], strict=False):
        if j >= len(t) or t[j] <= t[i]:
            continue
        R = pin.Quaternion(q[i][6], q[i][3], q[i][4], q[i][5]).toRotationMatrix()
        c, s_ = np.cos(yaw_of(R)), np.sin(yaw_of(R))
        d = (com[j, :2] - com[i, :2]) / (t[j] - t[i])
        errs.append(np.array([c * d[0] + s_ * d[1], -s_ * d[0] + c * d[1]]) - u)
    return float(np.sqrt(np.mean(np.sum(np.square(errs), axis=1)))) if errs else float("nan")


def walk_result(engine, cfg, ctrl, log, qp_ms, fails, fell, reason, t_fall, slip_max, sep_min,
            robot_name, torque_limit):
    arr = {k: np.asarray(v) for k, v in log.items()}
    t, com, q = arr["t"], arr["com"], arr["q"]
    td = ctrl.ps.touchdowns
    t_a = td[1] if len(td) >= 3 else ctrl.t_walk
    t_b = td[-1] if td and td[-1] > t_a else float(t[-1])
    ia, ib = int(np.searchsorted(t, t_a)), min(int(np.searchsorted(t, t_b)), t.size - 1)
    H = np.array([[np.cos(ctrl.yaw0), np.sin(ctrl.yaw0)],
                  [-np.sin(ctrl.yaw0), np.cos(ctrl.yaw0)]])
    if ib > ia:
        d = H @ (com[ib, :2] - com[ia, :2]) / (t[ib] - t[ia])
        dz = (com[ib, 2] - com[ia, 2]) / (t[ib] - t[ia])
        v_fi = [float(d[0]), float(dz), float(-d[1])]
    else:
        v_fi = [0.0, 0.0, 0.0]
    gait = cfg.gait
    W = float(gait.yaw_rate)
    yaw_all = np.unwrap([yaw_of(pin.Quaternion(x[6], x[3], x[4], x[5]).toRotationMatrix())
                         for x in q]) if t.size else np.zeros(1)
    yaws = yaw_all[ia:ib + 1] if ib > ia else np.zeros(1)
    psi = ctrl.yaw0 + W * np.maximum(t[ia:ib + 1] - ctrl.t_walk, 0.0) if ib > ia else \
        np.full(1, ctrl.yaw0)
    heading = float(np.degrees(np.max(np.abs(np.angle(np.exp(1j * (yaws - psi)))))))
    v_head, yaw_rate = [0.0, 0.0], 0.0
    if ib > ia:  # CoM displacement in the measured heading frame, and the mean yaw rate
        dp = np.diff(com[ia:ib + 1, :2], axis=0)
        c, s_ = np.cos(yaws[:-1]), np.sin(yaws[:-1])
        fwd = c * dp[:, 0] + s_ * dp[:, 1]
        left = -s_ * dp[:, 0] + c * dp[:, 1]
        v_head = [float(fwd.sum() / (t[ib] - t[ia])), float(left.sum() / (t[ib] - t[ia]))]
        yaw_rate = float((yaws[-1] - yaws[0]) / (t[ib] - t[ia]))
    i0 = int(np.searchsorted(t, ctrl.t_walk))
    ref_end = reference_path(com[i0, :2], ctrl.yaw0, np.array([gait.u_ref[0], -gait.u_ref[2]]),
                             W, float(t[-1] - t[i0]))
    psi_end = ctrl.yaw0 + W * float(t[-1] - t[i0])
    lateral = float(np.array([-np.sin(psi_end), np.cos(psi_end)]) @ (com[-1, :2] - ref_end))
    u_ref = np.asarray(cfg.gait.u_ref, dtype=float)
    ms = np.asarray(qp_ms)
    rms = cycle_velocity_rms(t, com, q, [x for x in td if t_a <= x <= t_b],
                              np.array([u_ref[0], -u_ref[2]]))
    return ClosedLoopResult(
        engine=str(engine.name), u_ref=tuple(float(x) for x in u_ref),
        steps_completed=int(ctrl.ps.steps), fell=bool(fell), fall_reason=reason,
        fall_time=t_fall, simulated_mean_velocity_world=v_fi,
        heading_drift_deg=heading, lateral_drift_m=abs(lateral),
        max_foot_slip_m=float(slip_max),
        min_foot_separation_m=float(sep_min) if np.isfinite(sep_min) else float("nan"),
        max_torque_nm=float(np.abs(arr["tau"]).max()) if arr["tau"].size else 0.0,
        qp_failures=int(fails), planner_slack_max=float(getattr(ctrl, "slack_max", 0.0)),
        control_qp_ms=duration_stats(list(ms)),
        duration_s=float(t[-1]),
        velocity_error_m_s=float(np.linalg.norm(np.asarray(v_fi) - u_ref)),
        velocity_error_rms=rms,
        robot=robot_name, yaw_rate_ref=W, simulated_mean_velocity_heading=v_head,
        simulated_mean_yaw_rate=yaw_rate, torque_limit_nm=[float(x) for x in torque_limit],
        arrays=arr)


__all__ = ["ClosedLoopResult", "cycle_velocity_rms", "duration_stats", "walk_result"]
