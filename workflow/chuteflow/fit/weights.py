"""The shear-zone fit's weights: the per-bin errors each weighting (fit.weighting) gives the
plug-parabola fit of a window-mean profile, and the noise record of the equal-weight fit.

Why equal weights are the default: the plug-parabola's misfit dominates the noise, so what a
fit returns is a projection of a misspecified model, and which projection depends on the
weights.  Weights from the noise of a run's own windows shrink as sigma/sqrt(n), so the
floored fit's target moves with the number of windows n (even with the exact noise): runs of
few windows estimate a larger beta than a campaign.  The equal-weight fit targets one beta at
every n (the evidence: studies/margins/weighting.md; tests/test_fits.py).
"""
from __future__ import annotations

import math

import numpy as np

from ..core import lsq
from ..core.shearzone import fit_shear_zone, plug_parabola


def window_se(u_windows):
    """Standard error of the window-mean profile from each bin's own window scatter; None
    for one window.  Noisy with few windows: see pooled_se, which the fits use."""
    u_windows = np.asarray(u_windows, float)
    n = u_windows.shape[0]
    return np.nanstd(u_windows, axis=0, ddof=1) / math.sqrt(n) if n > 1 else None


# `none` (default) = equal weights, ordinary least squares; `floored` = pooled noise plus the
# misfit floor; `pooled` = pooled noise alone; `window` = each bin's own window scatter
# (follows the noise of its weights).  Why equal weights: the module docstring.
WEIGHTINGS = ("none", "floored", "pooled", "window")
DEFAULT_WEIGHTING = "none"


def pooled_se(u_windows, symmetric: bool, smooth_bins: int = 5):
    """Standard error of the window-mean profile from a pooled noise model: the window
    variance of each bin, folded about y = 0 where the bin is symmetric and averaged over
    `smooth_bins` neighbouring bins, so that the weights carry the noise level's smooth
    dependence on y and not the scatter of a variance estimated from a few windows."""
    u_windows = np.asarray(u_windows, float)
    n = u_windows.shape[0]
    if n < 2:
        return None
    var = np.nanvar(u_windows, axis=0, ddof=1)
    if symmetric:
        var = 0.5 * (var + var[::-1])
    k = max(1, int(smooth_bins))
    if k > 1:
        ok = np.isfinite(var)
        pad = np.pad(np.where(ok, var, 0.0), (k // 2, k - 1 - k // 2), mode="edge")
        cnt = np.pad(ok.astype(float), (k // 2, k - 1 - k // 2), mode="edge")
        var = (np.convolve(pad, np.ones(k), "valid")
               / np.maximum(np.convolve(cnt, np.ones(k), "valid"), 1e-12))
    return np.sqrt(var / n)


def _chi2_excess(floor, r2, s2, dof):
    return float(np.sum(r2 / (s2 + floor * floor))) - dof


def misfit_floor(y, u, half_width, se, symmetric: bool, iterations: int = 4
                 ) -> tuple[float, float]:
    """The error floor f that, added in quadrature to the noise `se`, makes the plug-
    parabola's chi2/dof = 1 (0 if it is already <= 1), and chi2/dof with the noise alone.
    The DEM profile is not exactly a plug and two parabolas (the plug creeps); without a
    floor the fit follows whichever bins have the smallest noise.  Fixed point: solve
    sum r_i^2 / (se_i^2 + f^2) = dof for the current residuals r, refit, repeat."""
    from scipy.optimize import brentq

    y, u, se = (np.asarray(a, float) for a in (y, u, se))
    ok = np.isfinite(u) & np.isfinite(se)
    n_par = 3 if symmetric else 5
    dof = max(1, int(ok.sum()) - n_par)
    fit0 = fit_shear_zone(y, u, half_width, se, symmetric)
    chi0, fit, floor = fit0["chi2_per_dof"], fit0, 0.0
    if chi0 <= 1.0:
        return 0.0, chi0
    for _ in range(iterations):
        model = plug_parabola(y, half_width, fit["u_inf"], fit["us_lower"], fit["beta_lower"],
                              fit["us_upper"], fit["beta_upper"])
        r2 = ((model - u) ** 2)[ok]
        if _chi2_excess(0.0, r2, (se ** 2)[ok], dof) <= 0:
            break
        floor = float(brentq(_chi2_excess, 0.0, float(np.sqrt(r2.sum())) + 1e-9,
                             args=(r2, (se ** 2)[ok], dof), xtol=1e-7))
        fit = fit_shear_zone(y, u, half_width, np.sqrt(se ** 2 + floor ** 2), symmetric)
    return floor, chi0


def _ols_noise_record(y, mean, u_windows, half_width, symmetric: bool,
                      smooth_bins: int) -> dict:
    """For the equal-weight fit, what its residuals are against the pooled noise: chi2/dof
    and the floor that, added in quadrature to the noise, would make it 1 (a record of the
    misfit; the fit itself uses neither)."""
    se = np.maximum(pooled_se(u_windows, symmetric, smooth_bins), lsq.SE_FLOOR)
    fit = fit_shear_zone(y, mean, half_width, None, symmetric)
    model = plug_parabola(y, half_width, fit["u_inf"], fit["us_lower"], fit["beta_lower"],
                          fit["us_upper"], fit["beta_upper"])
    ok = np.isfinite(mean) & np.isfinite(se)
    r2, s2 = ((model - mean) ** 2)[ok], (se ** 2)[ok]
    dof = max(1, int(ok.sum()) - (3 if symmetric else 5))
    chi0 = float(np.sum(r2 / s2)) / dof
    floor = 0.0
    if chi0 > 1.0:
        from scipy.optimize import brentq

        floor = float(brentq(_chi2_excess, 0.0, float(np.sqrt(r2.sum())) + 1e-9,
                             args=(r2, s2, dof), xtol=1e-7))
    return {"error_floor": floor, "chi2_per_dof_noise": chi0}


def fit_errors(y, u_windows, half_width, symmetric: bool, weighting: str = DEFAULT_WEIGHTING,
               smooth_bins: int = 5) -> tuple[np.ndarray | None, dict]:
    """The per-bin errors a weighting gives the fit of the window-mean profile (None: equal
    weights), and what it chose or, for equal weights, measured (chi2/dof with the noise
    alone, the floor)."""
    if weighting not in WEIGHTINGS:
        raise ValueError(f"fit.weighting must be one of {WEIGHTINGS}, got {weighting!r}")
    mean = np.nanmean(np.asarray(u_windows, float), axis=0)
    if np.asarray(u_windows).shape[0] < 2:
        return None, {"error_floor": math.nan, "chi2_per_dof_noise": math.nan}
    if weighting == "none":
        return None, _ols_noise_record(y, mean, u_windows, half_width, symmetric, smooth_bins)
    if weighting == "window":
        se = window_se(u_windows)
    else:
        se = pooled_se(u_windows, symmetric, smooth_bins)
    se = np.maximum(se, lsq.SE_FLOOR)
    floor, chi0 = (misfit_floor(y, mean, half_width, se, symmetric) if weighting == "floored"
                   else (0.0, fit_shear_zone(y, mean, half_width, se, symmetric)["chi2_per_dof"]))
    return np.sqrt(se ** 2 + floor ** 2), {"error_floor": floor, "chi2_per_dof_noise": chi0}


def noise_variant_betas(y, u_windows, half_width, symmetric: bool) -> list[float]:
    """beta of the floored fit with the noise estimated otherwise: smoothed over 3 and over
    9 bins, and each bin's own window scatter under the floor.  The estimator does not
    follow its weights when these stay within a fraction of beta's error."""
    mean = np.nanmean(np.asarray(u_windows, float), axis=0)
    out = []
    for k in (3, 9):
        e, _ = fit_errors(y, u_windows, half_width, symmetric, "floored", k)
        out.append(fit_shear_zone(y, mean, half_width, e, symmetric)["beta"])
    e, _ = fit_errors(y, u_windows, half_width, symmetric, "window")
    floor, _ = misfit_floor(y, mean, half_width, e, symmetric)
    out.append(fit_shear_zone(y, mean, half_width, np.hypot(e, floor), symmetric)["beta"])
    return out
