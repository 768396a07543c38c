"""Final approach logic: noise margin, touchdown permission and go-around (near phase).

Heights h [m] are those of the lowest foot above the pad's surface (estimated; a quad tilted
by theta carries its feet ``gear_radius`` sin(theta) lower), e_xy [m] the estimated horizontal
offset of the quad from the pad centre, v_xy [m/s] the horizontal relative speed.

* Margin: the approach constraint's floor sits ``margin0 + k_sigma sigma`` above the surface, sigma
  [m] the std of the relative height estimate (quad and pad filters); the quad hovers
  ``hover_offset`` above that floor until it may touch. * Touchdown: allowed once |e_xy| <=
  touch_tol, |e_xy| + k_sigma_xy sigma_xy <= dock_tol (confident of landing within the docking
  tolerance; sigma_xy the std of the horizontal offset estimate) and |v_xy| <= touch_speed while h
  <= floor + ``touch_window``, held for ``touch_hold`` s (one noisy sample inside the tolerance does
  not start a touchdown).  With position fixes noisier than ``hold_fix_max`` (std [m]) the filtered
  offset jitters by about the tolerance and seldom stays inside it for the hold, which then costs
  more landings than it saves (docs/robustness.md): it is waived, and the first sample that meets
  the conditions starts the touchdown.  The target then goes ``touch_depth`` below the surface (the
  contact stops it) and the floor with it. While still ``touch_abort_h`` above the surface, an
  offset beyond ``touch_abort`` pauses the descent (the height is held) until the offset is back
  within ``touch_tol``; held for ``t_wait`` s, it becomes a go-around. * Aim: a quad leaning by
  theta to hold a wind lands on its lowest feet and, when the thrust goes (its touchdown tilt held
  through the ramp, ``GovernorConfig.hold_tilt``), levels about them while its load builds up: its
  origin moves by ~``pivot_radius`` (1 - cos theta) toward where its z axis leans (geometric part
  0.10-0.14 m for the feet, the rest stick-slip; 0.35 m fitted on closed-loop steady 4 N and 5 N
  wind runs), so the near phase aims that much short of the pad centre (``Governor``). * Integral
  action below ``h_close`` and within ``int_radius`` of the aim (gain ``k_int``, bound ``int_max``)
  on the horizontal offset removes the LMPC's tracking bias under a steady force (conditional
  integration: an overshoot on the way in does not wind it up). * Go-around: below ``h_close`` and
  outside the approach cone widened by ``e_ga`` (|e_xy| > (h + b) / kappa + e_ga, the cone of
  ``lmpc.ApproachConstraint``) for ``t_ga`` s, or ``t_wait`` s at the floor without touchdown
  permission (or with the touchdown descent paused): climb to ``h_safe`` and retry once above ``0.8
  h_safe`` (at most ``max_go_arounds`` retries; after that it holds ``h_safe``). * Lift-off: a
  landing that the rest check finds off the centre (``uav_ugv.landing.resting``) lifts off to the
  hover height (``relaunch``; 'lift-off' until the feet are ``hover_offset`` / 2 above the floor and
  ``relaunch_hover`` s have passed), then descends and touches down again as above: a hop, not a
  climb to ``h_safe`` (the filtered offset's error is correlated over ~1 s; after the wait the next
  landing is a fresh draw). Counted in ``go_arounds`` and in ``relaunches`` (at most
  ``max_relaunches``; the flights' retries are bounded by ``max_go_arounds`` apart from them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class LandingConfig:
    """Final-approach parameters (lengths [m], speeds [m/s], times [s])."""

    margin0: float = 0.005
    k_sigma: float = 3.0
    hover_offset: float = 0.04
    touch_tol: float = 0.01
    touch_hold: float = 0.3  # [s] the touchdown conditions must hold this long
    touch_speed: float = 0.08
    touch_window: float = 0.06
    touch_depth: float = 0.06
    touch_abort: float = 0.015  # [m] offset that pauses the touchdown descent ...
    touch_abort_h: float = 0.01  # [m] ... while the feet are still this high
    dock_tol: float = 0.02  # [m] the docking tolerance the touchdown must be confident of
    k_sigma_xy: float = 0.0  # off: the rover filter is conservative over message delays
    h_close: float = 0.25
    e_ga: float = 0.03
    t_ga: float = 0.5
    t_wait: float = 4.0
    kappa: float = 0.5
    b: float = 0.03
    h_safe: float = 0.6
    max_go_arounds: int = 5
    max_relaunches: int = 10
    relaunch_hover: float = 1.0  # [s] least time in the air after a lift-off
    lift_factor: float = 1.2  # lift-off thrust over the touchdown thrust (uav_ugv.landing.resting)
    gear_radius: float = 0.1414  # [m] horizontal distance of the feet from the body origin
    pivot_radius: float = 0.35  # [m] landing-shift length (fitted, see the docstring)
    k_int: float = 0.3  # [1/s] integral gain on the horizontal offset below h_close
    int_max: float = 0.1  # [m] bound of the integral's reference shift
    int_radius: float = 0.05  # [m] it integrates only within this offset (no approach wind-up)
    hold_fix_max: float = 0.025  # [m] no touch_hold with position fixes noisier than this
    rest_settle: float = 0.5  # [s] after touchdown the rest check starts ...
    rest_check: float = 8.0  # [s] ... and averages the relative fixes at most this long
    k_rest: float = 3.0  # kept once |mean| + k_rest std(mean) <= dock_tol (uav_ugv.landing.resting)
    k_lift: float = 1.0  # lifts off once |mean| - k_lift std(mean) > dock_tol
    rest_min_fixes: int = 25  # the check looks from this many fixes on; fewer: kept
    camera_rest_tol: float = 0.01  # [m] the check's tolerance on the camera's fixes (0.1 mm
    camera_rest_min_fixes: int = 5  # std each): it looks from this many of them on


@dataclass
class LandingAux:
    """What the estimators and sensors give the governor besides the two states.

    d_hat [N]: external force estimate (world); pad_offset [m]: pad centre minus the rover's
    ground point (dx, dy) and the pad's z (NED), pad_rate [m/s] its rate; sigma [m]: std of
    the relative height
    estimate, sigma_xy [m] that of the horizontal offset; sigma_fix [m]: std of the agents'
    position fixes (the filters' measurement noise); contact: the gear has touched the platform
    and not lifted off since (gear switches); rel_fixes: the quad's fixes relative to the pad centre
    (``uav_ugv.estimation.kalman.RelativeFixes.rows`` or the camera's, for the rest check).
    """

    d_hat: np.ndarray | None = None
    pad_offset: np.ndarray | None = None
    pad_rate: np.ndarray | None = None
    sigma: float = 0.0
    sigma_xy: float = 0.0
    sigma_fix: float = 0.0
    contact: bool = False
    rel_fixes: np.ndarray | None = None
    camera_fixes: bool = False  # rel_fixes are the camera's (the rest check's camera_* values)

    def arrays(self) -> list[np.ndarray]:
        out = [np.atleast_1d(np.asarray([self.sigma, self.sigma_xy, self.sigma_fix], float))]
        out += [np.asarray(a, float) for a in (self.d_hat, self.pad_offset, self.pad_rate,
                                               self.rel_fixes) if a is not None]
        return out


class FinalApproach:
    """State machine of the near phase: 'descend' -> 'touch', or -> 'go-around' -> 'descend';
    after a landing off the centre 'lift-off' -> 'descend'."""

    def __init__(self, cfg: LandingConfig | None = None) -> None:
        self.cfg = cfg or LandingConfig()
        self.phase = "descend"
        self.go_arounds = 0
        self.relaunches = 0
        self._lift_t: float | None = None  # first sample after the last lift-off
        self._bad_since: float | None = None
        self._close_since: float | None = None
        self._ready_since: float | None = None
        self.paused = False  # touch phase: descent held while realigning
        self._paused_since = 0.0

    def relaunch(self) -> None:
        """Lift off from the platform after a landing off the centre (counted as a
        go-around)."""
        self.go_arounds += 1
        self.relaunches += 1
        self.phase = "lift-off"
        self._lift_t = None
        self.paused = False
        self._bad_since = self._close_since = self._ready_since = None

    def margin(self, sigma: float) -> float:
        """Floor height above the surface [m] for the relative-height std ``sigma`` [m]."""
        return self.cfg.margin0 + self.cfg.k_sigma * max(float(sigma), 0.0)

    def update(self, t: float, h: float, e_xy: float, v_xy: float,
               sigma: float, sigma_xy: float = 0.0, sigma_fix: float = 0.0
               ) -> tuple[float, float]:
        """(target height, floor height) above the surface [m] (negative: below it);
        ``sigma_xy`` [m] the std of the horizontal offset estimate, ``sigma_fix`` [m] that of
        the position fixes."""
        c = self.cfg
        floor = self.margin(sigma)
        if self.phase == "go-around":
            if h >= 0.8 * c.h_safe and self.go_arounds - self.relaunches <= c.max_go_arounds:
                self.phase = "descend"
                self._bad_since = self._close_since = None
            else:
                return c.h_safe, floor
        if self.phase == "lift-off":
            self._lift_t = t if self._lift_t is None else self._lift_t
            if h < floor + 0.5 * c.hover_offset or t - self._lift_t < c.relaunch_hover - 1e-9:
                return floor + c.hover_offset, floor
            self.phase = "descend"
        low = h <= floor + c.touch_window + 0.02
        self._close_since = (t if self._close_since is None else self._close_since) \
            if low else None
        bad = h < c.h_close and e_xy > (max(h, 0.0) + c.b) / c.kappa + c.e_ga
        self._bad_since = (t if self._bad_since is None else self._bad_since) if bad else None
        waited = (self.phase == "descend" and self._close_since is not None
                  and t - self._close_since >= c.t_wait)
        if (self._bad_since is not None and t - self._bad_since >= c.t_ga) or waited:
            self.go_arounds += 1
            self.phase = "go-around"
            return c.h_safe, floor
        ready = (self.phase == "descend" and h <= floor + c.touch_window and e_xy <= c.touch_tol
                 and v_xy <= c.touch_speed and e_xy + c.k_sigma_xy * sigma_xy <= c.dock_tol)
        self._ready_since = (t if self._ready_since is None else self._ready_since) \
            if ready else None
        hold = c.touch_hold if sigma_fix <= c.hold_fix_max else 0.0
        if self._ready_since is not None and t - self._ready_since >= hold - 1e-9:
            self.phase = "touch"
        if self.phase == "touch":
            # drifted off while descending: hold the height and realign, then go on
            if h > c.touch_abort_h and (e_xy > c.touch_abort
                                        or (self.paused and e_xy > c.touch_tol)):
                if not self.paused:
                    self.paused, self._paused_since = True, t
                elif t - self._paused_since >= c.t_wait:  # cannot realign: climb, retry
                    self.paused = False
                    self.go_arounds += 1
                    self.phase = "go-around"
                    return c.h_safe, floor
                return h, -c.touch_depth
            self.paused = False
            return -c.touch_depth, -c.touch_depth
        return floor + c.hover_offset, floor
