"""The steady state: window statistics, the steady / lost / jammed state machine, and the
precision target that keeps a run measuring."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.stats import se_of_mean


def window_profile(y, dx, travel, half_width, bin_width):
    """Binned relative displacement u(y) = <dx>/dX of grains (paper section II)."""
    edges = np.arange(-half_width, half_width + 1e-9, bin_width)
    idx = np.clip(np.digitize(y, edges) - 1, 0, len(edges) - 2)
    n = np.bincount(idx, minlength=len(edges) - 1)
    s = np.bincount(idx, weights=dx, minlength=len(edges) - 1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return s / np.maximum(n, 1) / travel * np.where(n > 0, 1.0, np.nan)



class PrecisionTarget:
    """Measure until a stated precision: the run keeps measuring windows until
    the standard errors of its own beta and u(y), from the window-to-window scatter
    (consecutive 10-d windows are uncorrelated, lag-1 0.02), reach its share of the
    target, capped by max_travel.  Targets of 0 are off."""

    def __init__(self, q: dict | None, half_width: float, symmetric: bool, y_bins):
        q = q or {}
        self.beta_target = float(q.get("run_beta_se", 0.0))
        self.u_target = float(q.get("run_u_se", 0.0))
        self.b, self.symmetric, self.y = half_width, symmetric, np.asarray(y_bins)
        self.reset()

    @property
    def active(self) -> bool:
        return self.beta_target > 0 or self.u_target > 0

    def reset(self) -> None:
        """Steady state was lost: the windows measured so far no longer count."""
        self.betas: list[float] = []
        self.profiles: list[np.ndarray] = []

    def add(self, profile: np.ndarray) -> None:
        from ..core.shearzone import FitError, fit_shear_zone

        self.profiles.append(profile)
        if self.beta_target > 0:
            try:
                self.betas.append(fit_shear_zone(self.y, profile, self.b, None,
                                                 self.symmetric)["beta"])
            except FitError:
                self.betas.append(math.nan)

    def reached(self) -> dict:
        m = len(self.profiles)
        beta_se = u_se = math.inf
        if m >= 2:
            b = np.array(self.betas, float)
            b = b[np.isfinite(b)]
            if len(b) >= 2:
                beta_se = se_of_mean(b)
            with np.errstate(invalid="ignore"):
                u_se = float(np.sqrt(np.nanmean(np.nanvar(np.array(self.profiles), axis=0,
                                                          ddof=1))) / math.sqrt(m))
        ok = ((self.beta_target <= 0 or beta_se <= self.beta_target)
              and (self.u_target <= 0 or u_se <= self.u_target))
        return {"beta_se": beta_se, "u_se": u_se, "met": ok, "windows": m}

    def windows_needed(self) -> int:
        """Measured windows the targets need, from the scatter so far (1/sqrt(m) law)."""
        r = self.reached()
        m = max(r["windows"], 1)
        need = m
        for se, target in ((r["beta_se"], self.beta_target), (r["u_se"], self.u_target)):
            if target > 0 and np.isfinite(se):
                need = max(need, int(math.ceil(m * (se / target) ** 2)))
            elif target > 0:
                need = max(need, m + 2)
        return need



@dataclass(frozen=True)
class WindowStats:
    """What the steady-state monitor needs of one finished window."""
    start: float          # plate travel at the window's start (d)
    end: float            # plate travel at its end (d)
    flux: float           # band flux, eq. 1 (1 in steady state)
    change: float         # mean |u_k(y) - u_{k-1}(y)| against the previous window
    flux_all: float       # whole-column relative velocity (1: it follows the plate)
    top_speed: float      # speed of the column top over the plate speed
    lid_balanced: bool = True  # the lid servo's balance (always True without a servo)



@dataclass(frozen=True)
class Verdict:
    measuring: bool   # the window counts as measured in steady state
    lost: bool        # steady state was withdrawn at this window
    done: bool        # enough windows measured: stop
    jammed: bool      # the column has arched: stop, flagged



class SteadyMonitor:
    """Steady-state / loss / jam state machine of one run, fed window by window.

    States: transient -> steady (onset: after `min_travel`, the flux averaged with the
    previous window within `steady_flux_tol` of eq. 1, the profile within
    `steady_profile_tol` of the previous window, a closed column following the plate and
    the lid balanced) -> done after `measure_windows` steady windows.  A steady window
    whose own flux is off by more than `steady_loss_tol` (or a closed column that stops
    following the plate) withdraws steady state: the windows measured so far are
    un-flagged and onset must be shown again.  Independently, a column top slower than
    `jam_top_speed` for `jam_windows` windows after `min_travel` has jammed."""

    def __init__(self, p: dict, closed: bool):
        self.min_travel = float(p["min_travel"])
        self.flux_tol, self.profile_tol = p["steady_flux_tol"], p["steady_profile_tol"]
        self.loss_tol, self.measure_windows = p["steady_loss_tol"], int(p["measure_windows"])
        self.jam_top_speed, self.jam_windows = p["jam_top_speed"], int(p["jam_windows"])
        self.closed = closed
        self.flags: list[int] = []    # per window: 1 if measured in steady state
        self.fluxes: list[float] = []
        self.onset = math.nan          # plate travel at the first steady window's start
        self.n_measured = self.n_resets = self.n_jam = 0
        self.jammed = False

    @property
    def steady(self) -> bool:
        return not math.isnan(self.onset)

    def window(self, w: WindowStats) -> Verdict:
        # single windows scatter by a few percent (intermittent slips of the whole
        # column): onset uses the flux over this and the previous window
        flux2 = 0.5 * (w.flux + self.fluxes[-1]) if self.fluxes else w.flux
        follows = abs(w.flux_all - 1.0) <= self.loss_tol if self.closed else True
        slow = w.end >= self.min_travel and w.top_speed < self.jam_top_speed
        self.n_jam = self.n_jam + 1 if slow else 0
        steady_now = (w.start >= self.min_travel - 1e-9 and abs(flux2 - 1.0) <= self.flux_tol
                      and w.change <= self.profile_tol and follows and w.lid_balanced)
        lost = self.steady and (abs(w.flux - 1.0) > self.loss_tol or not follows)
        if lost:
            for j in range(len(self.flags) - self.n_measured, len(self.flags)):
                self.flags[j] = 0
            self.onset, self.n_measured = math.nan, 0
            self.n_resets += 1
            steady_now = False
        if not self.steady and steady_now:
            self.onset = w.start
        measuring = self.steady
        self.n_measured += int(measuring)
        self.flags.append(int(measuring))
        self.fluxes.append(w.flux)
        done = self.n_measured >= self.measure_windows
        self.jammed = not done and self.n_jam >= self.jam_windows
        return Verdict(measuring, lost, done, self.jammed)
