"""What the signed momentum balance measures, term by term (issue 22).

The profile stage's signed balance is the least-squares slope of the window's tau(y) over
the core |y| <= c = b - wall_exclusion, over cos theta, minus 1 (eq. 2/7).  Integrating by
parts, the slope of a straight line fitted to f(y) on [-c, c] is the mean of f'(y) weighted
by (c^2 - y^2): it weights the channel's centre most.  Momentum along the flow, slice by
slice (h the height above the plate, sigma in rho_b g d, rho_b the band's bulk density),
is (d tau/dy)/cos theta = rho(y)/rho_b + (d sigma_x/dh (y))/cos theta, so

    balance = <rho/rho_b - 1>_w + <d sigma_x/dh>_w / cos theta,  <.>_w the (c^2 - y^2) mean,

where d sigma_x/dh is the along-flow gradient of sigma_x at each y across the band: on the
band's average along the flow, exactly (sigma_x at its upper cut - at its lower cut)/L at
that y, from the cuts' own contacts (cut_sigma_x_*_y; a line fitted to the slices inside the
band weights the band's middle and differs where sigma_x(h) is curved).  The band's force
budget sees only the mean of that gradient over the whole width (walls' share - 1 =
(sigma_x upper - sigma_x lower)/(rho_b g cos theta L), up to the small difference between the
band's own mass and rho_b 2b L), so the balance also carries the cross-section's
redistribution: sigma_x falling along h over the core while it rises over the outer parts
leaves the budget balanced and the balance negative.

Pure functions of a profile dataset (no stage imports this module: it reruns nothing).
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.stats import seed_se


def window_balance(prof: xr.Dataset, wall_exclusion: float) -> np.ndarray:
    """Signed momentum balance (d tau/dy)/cos(theta) - 1 of every window (as the profile
    stage's momentum_balance, window by window)."""
    y = prof["y"].values
    b = float(prof.attrs["half_width"])
    core = np.abs(y) <= b - wall_exclusion
    expected = math.cos(math.radians(float(prof.attrs["tilt_deg"])))
    return np.array([np.polyfit(y[core], t[core], 1)[0] / expected - 1.0
                     for t in prof["tau_window"].values])


TERMS = ("balance", "gradient", "density", "predicted", "walls", "gradient_width",
         "gradient_core", "gradient_outer")


def slope_weights(y: np.ndarray, c: float) -> np.ndarray:
    """Normalised weights (c^2 - y^2) on |y| <= c, zero outside: the least-squares slope
    of f on [-c, c] is sum(w f') for these w."""
    w = np.where(np.abs(y) <= c, c ** 2 - y ** 2, 0.0)
    return w / w.sum()


def cell_weights(y_cell: np.ndarray, c: float, fine: int = 400) -> np.ndarray:
    """slope_weights averaged over each y cell (cells of equal width, centred on y_cell)."""
    dy = float(y_cell[1] - y_cell[0])
    off = (np.arange(fine) + 0.5) / fine - 0.5
    w = np.array([np.clip(c ** 2 - (yc + off * dy) ** 2, 0.0, None).mean() for yc in y_cell])
    w = w * (np.abs(y_cell) <= c + 0.5 * dy)
    return w / w.sum()


def window_terms(prof: xr.Dataset, wall_exclusion: float) -> dict:
    """Per window: the measured balance and its terms (module docstring), all in units of
    the band's weight per length; `predicted` = gradient + density, `walls` = the walls'
    share of the band's weight - 1 (the band's budget), gradient_width/core/outer the mean
    d sigma_x/dh over the width, |y| <= b/2 and |y| > b/2 (from the cuts)."""
    for key in ("tau_window", "rho_window", "cut_sigma_x_upper_y_window",
                "cut_sigma_x_lower_y_window", "budget_wall_window"):
        if key not in prof:
            raise KeyError(f"profile lacks {key!r}: made before the along-flow fields "
                           "(rerun its profile stage)")
    b = float(prof.attrs["half_width"])
    c = b - wall_exclusion
    cos_t = math.cos(math.radians(float(prof.attrs["tilt_deg"])))
    density = prof["rho_window"].values @ slope_weights(prof["y"].values, c) - 1.0
    length = float(prof.attrs["band_h_hi"]) - float(prof.attrs["band_h_lo"])
    y_cell = prof["y_cell"].values
    grad = (prof["cut_sigma_x_upper_y_window"].values
            - prof["cut_sigma_x_lower_y_window"].values) / length / cos_t
    weighted = grad @ cell_weights(y_cell, c)
    inner = np.abs(y_cell) <= 0.5 * b
    # the balance itself as the profile stage and the error model compute it
    return {"balance": window_balance(prof, wall_exclusion), "gradient": weighted,
            "density": density, "predicted": weighted + density,
            "walls": -prof["budget_wall_window"].values - 1.0,
            "gradient_width": grad.mean(axis=1),
            "gradient_core": grad[:, inner].mean(axis=1),
            "gradient_outer": grad[:, ~inner].mean(axis=1)}


def _by_seed(values: np.ndarray, seeds: np.ndarray) -> list[np.ndarray]:
    """The windows of each seed, in seed order."""
    return [values[seeds == s] for s in np.unique(seeds)]


def seed_mean_se(values: np.ndarray, seeds: np.ndarray) -> tuple[float, float, str]:
    """Mean over seeds of their window means and its error: between seeds with >= 3 seeds,
    else between windows (which misses the realisation's own variance: marked "windows")."""
    se, basis = seed_se(values, seeds, min_seeds=3)
    if basis == "seeds":
        return float(np.mean([w.mean() for w in _by_seed(values, seeds)])), float(se), basis
    return float(values.mean()), float(se), basis


def seed_scatter(values: np.ndarray, seeds: np.ndarray) -> float:
    """Scatter of the seeds' means over what their windows' scatter implies (1: windows
    independent of the realisation); NaN below 3 seeds."""
    runs = _by_seed(values, seeds)
    if len(runs) < 3:
        return math.nan
    within = math.sqrt(np.mean([w.var(ddof=1) / len(w) for w in runs]))
    return float(np.std([w.mean() for w in runs], ddof=1) / within)


def seed_persistence(values: np.ndarray, seeds: np.ndarray) -> tuple[float, float]:
    """How much of a per-window quantity belongs to its run: the lag-1 correlation of
    consecutive windows about their seed's mean (-1/(n-1) for n independent windows) and
    the intraclass correlation, the between-seed share of the variance (0: none)."""
    runs = _by_seed(values, seeds)
    dev = [w - w.mean() for w in runs]
    a = np.concatenate([d[:-1] for d in dev])
    b = np.concatenate([d[1:] for d in dev])
    lag1 = float((a * b).sum() / math.sqrt((a * a).sum() * (b * b).sum()))
    n = np.mean([len(w) for w in runs])
    within = float(np.mean([w.var(ddof=1) for w in runs]))
    between = max(float(np.var([w.mean() for w in runs], ddof=1)) - within / n, 0.0)
    return lag1, between / (between + within)
