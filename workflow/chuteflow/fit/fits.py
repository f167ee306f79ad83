"""Fit stage: shear-zone thickness from the plug-plus-parabolic-layers profile (section III).

    u(y) = U_inf - (U_s/2) (|y| - b + beta)^2 [1 + sgn(|y| - b + beta)]

i.e. a plug U_inf in the centre and parabolic layers of thickness beta at the
walls; the wall velocity is U_inf - U_s beta^2.  For tilted bins each wall gets
its own (U_s, beta).  Uncertainties come from resampling whole windows (and
seeds), never from the fit's covariance alone; its weights are chuteflow.fit.weights.  Pure
functions of profile datasets; the stage's reading and writing is chuteflow.stages.fit.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.io import var
from ..core.shearzone import FitError, fit_shear_zone, plug_parabola  # noqa: F401

# the weights of the fit (fit.weighting), part of this module's interface
from .weights import (  # noqa: F401
    DEFAULT_WEIGHTING,
    WEIGHTINGS,
    fit_errors,
    misfit_floor,
    noise_variant_betas,
    pooled_se,
    window_se,
)

DEFECT_LEVELS = {"10": 0.1, "e": math.exp(-1.0)}


def defect_width(y, u, half_width, level, symmetric=True):
    """Shape-free thickness of the wall layers: the distance from the wall at which the
    velocity defect D = (U_max - u) / (U_max - u_wall) first falls to `level`.

    No profile shape is assumed (the plug-parabola's beta is tied to its parabola, and a
    width-independent shape of another form fitted by it gives a beta that grows with the
    width).  u_wall is the bin next to the wall, U_max the largest binned velocity;
    symmetric profiles are folded about y = 0 first.  The crossing is interpolated
    linearly between bins; a profile whose defect never reaches `level` before the
    maximum (layers merged) returns the distance from the wall to the maximum.
    For a parabolic layer of thickness beta (u_wall at the wall) the width is
    beta (1 - sqrt(level)): 0.68 beta at 10%, 0.39 beta at 1/e.
    Returns (width at y = -b, width at y = +b)."""
    y = np.asarray(y, float)
    u = np.asarray(u, float)
    b = float(half_width)
    if symmetric:
        order = np.argsort(y)
        y, u = y[order], u[order]
        u = 0.5 * (u + u[::-1])  # bins are symmetric about y = 0
    imax = int(np.nanargmax(u))
    u_max = float(u[imax])
    out = []
    for idx in (np.arange(0, imax + 1), np.arange(len(u) - 1, imax - 1, -1)):
        xi = b - np.abs(y[idx]) if symmetric else np.abs(y[idx] - (-b if idx[0] == 0 else b))
        uu = u[idx]
        ok = np.isfinite(uu)
        xi, uu = xi[ok], uu[ok]
        drop = u_max - uu[0]
        if len(uu) < 2 or drop <= 0:
            out.append(float(xi[0]) if len(xi) else math.nan)
            continue
        D = (u_max - uu) / drop
        below = np.nonzero(D <= level)[0]
        j = int(below[0]) if len(below) else len(D) - 1
        if j == 0 or not len(below):
            out.append(float(xi[j]))
            continue
        f = (D[j - 1] - level) / (D[j - 1] - D[j])
        out.append(float(xi[j - 1] + f * (xi[j] - xi[j - 1])))
    return out[0], out[1]


def defect_widths(y, u, half_width, symmetric=True) -> dict:
    """defect_width at every level of DEFECT_LEVELS, per wall and their mean."""
    res = {}
    for name, level in DEFECT_LEVELS.items():
        lo, up = defect_width(y, u, half_width, level, symmetric)
        res[f"delta_{name}_lower"], res[f"delta_{name}_upper"] = lo, up
        res[f"delta_{name}"] = 0.5 * (lo + up)
    return res


BOOT_KEYS = ("beta", "beta_lower", "beta_upper", "u_inf", "u_wall_lower", "u_wall_upper",
             *(f"delta_{n}{w}" for n in DEFECT_LEVELS for w in ("", "_lower", "_upper")))


def bootstrap_fit(y, u_windows, half_width, groups, symmetric=True, n_boot=200, seed=0,
                  weighting: str = DEFAULT_WEIGHTING, smooth_bins: int = 5):
    """Fit the mean profile; its uncertainty from a two-level bootstrap: resample the
    seeds (independent runs), then the windows within each drawn seed.  With only two
    seeds a seed-only bootstrap has three distinct resamples and understates the error
    (the seed-level variance of a multi-seed study covers that: chuteflow.fit.seed_variance); the
    window level adds the time fluctuations of the profile (windows 10 d apart are
    treated as exchangeable within a run; the trade study checks their correlation).
    Every resample is fitted with the central fit's errors (`fit_errors`), so that the
    spread is the data's, not the weights'.  beta of every other weighting is recorded
    beside (`beta_<weighting>`): the answer must not depend on it."""
    rng = np.random.default_rng(seed)
    u_windows = np.asarray(u_windows, float)
    mean = np.nanmean(u_windows, axis=0)
    n = u_windows.shape[0]
    se, chosen = fit_errors(y, u_windows, half_width, symmetric, weighting, smooth_bins)
    central = fit_shear_zone(y, mean, half_width, se, symmetric)
    central.update(defect_widths(y, mean, half_width, symmetric))
    central.update(chosen, weighting=weighting)
    if se is None:
        # equal weights: the fit's chi2 is against the pooled noise, not a sum of squares in
        # units of V^2 (one window: no noise estimate, NaN)
        central["chi2_per_dof"] = chosen["chi2_per_dof_noise"]
    for other in WEIGHTINGS:
        se_o = se if other == weighting else fit_errors(y, u_windows, half_width, symmetric,
                                                        other, smooth_bins)[0]
        try:
            central[f"beta_{other}"] = (central["beta"] if other == weighting else
                                        fit_shear_zone(y, mean, half_width, se_o,
                                                       symmetric)["beta"])
        except FitError:
            central[f"beta_{other}"] = math.nan
    groups = np.asarray(groups)
    samples = {k: [] for k in BOOT_KEYS}
    members = [np.nonzero(groups == g)[0] for g in np.unique(groups)]
    for _ in range(n_boot if n > 1 else 0):
        pick = rng.integers(0, len(members), len(members))
        rows = np.concatenate([rng.choice(members[g], len(members[g])) for g in pick])
        u_boot = np.nanmean(u_windows[rows], axis=0)
        try:
            r = fit_shear_zone(y, u_boot, half_width, se, symmetric)
        except FitError:
            continue
        r.update(defect_widths(y, u_boot, half_width, symmetric))
        for k in BOOT_KEYS:
            samples[k].append(r[k])
    for k in BOOT_KEYS:
        s = np.array(samples[k])
        if len(s) >= 10:
            central[k + "_lo"], central[k + "_hi"] = (float(np.percentile(s, 2.5)),
                                                      float(np.percentile(s, 97.5)))
            central[k + "_se"] = float(np.std(s, ddof=1))
        else:
            central[k + "_lo"] = central[k + "_hi"] = central[k + "_se"] = math.nan
    return central


def fit_profile(prof, p: dict) -> dict:
    """bootstrap_fit of a profile dataset with the fit section `p` (symmetric layers in
    vertical bins)."""
    return bootstrap_fit(prof["y_bin"].values, prof["u_window"].values,
                         float(prof.attrs["half_width"]), prof["seed"].values,
                         float(prof.attrs["tilt_deg"]) == 0.0, p["n_boot"], p["bootstrap_seed"],
                         p.get("weighting", DEFAULT_WEIGHTING), p.get("smooth_bins", 5))


# --- the fit dataset --------------------------------------------------------------
def _defect_names() -> dict:
    """long_names of the shape-free widths delta_<level> (both walls, each wall)."""
    out = {}
    for n, level in DEFECT_LEVELS.items():
        what = ("shape-free layer width: distance from the wall where (U_max - u)/(U_max - "
                f"u_wall) falls to {level:.3g}")
        out.update({f"delta_{n}": what + " (mean of both walls)",
                    f"delta_{n}_lower": what + " (wall y = -b)",
                    f"delta_{n}_upper": what + " (wall y = +b)"})
    return out


FIT_UNITS = {"beta": "d", "u_inf": "1", "us": "1/d^2", "u_wall": "1", "chi2": "1", "rms": "1",
             "error_floor": "1", **{f"delta_{n}": "d" for n in DEFECT_LEVELS}}
FIT_NAMES = {
    "beta": "shear-zone thickness (mean of both walls)",
    "beta_lower": "shear-zone thickness at the wall y = -b",
    "beta_upper": "shear-zone thickness at the wall y = +b",
    "u_inf": "plug velocity U_inf over plate speed",
    "us": "curvature U_s of the parabolic layer", "us_lower": "U_s at y = -b",
    "us_upper": "U_s at y = +b",
    "u_wall_lower": "fitted velocity at the wall y = -b (slip)",
    "u_wall_upper": "fitted velocity at the wall y = +b (slip)",
    "chi2_per_dof": ("reduced chi-square of the fit against its errors (floored: 1; equal "
                     "weights: against the pooled noise)"),
    "rms": "rms residual of the fit",
    "chi2_per_dof_noise": "reduced chi-square of the fit against the pooled noise alone",
    "error_floor": ("error floor that, in quadrature with the pooled noise, gives chi2/dof = 1 "
                    "(floored: added to the weights; equal weights: a record of the misfit)"),
    **{f"beta_{w}": f"beta fitted with the {w} weighting (fits.WEIGHTINGS)" for w in WEIGHTINGS},
    **_defect_names(),
}
_BOOT_SUFFIX = {"lo": " (2.5% bootstrap)", "hi": " (97.5% bootstrap)", "se": " (bootstrap sd)"}


def fit_variables(res: dict) -> dict:
    """The scalar variables of a fit result (fit_profile): every named value, its
    bootstrap bounds and sd, and the flags."""
    data = {}
    for k, v in res.items():
        base = k.rsplit("_", 1)[0] if k.endswith(("_lo", "_hi", "_se")) else k
        if base not in FIT_NAMES:
            continue
        extra = _BOOT_SUFFIX.get(k.rsplit("_", 1)[1], "") if base != k else ""
        unit = next((u for key, u in FIT_UNITS.items() if base.startswith(key)), "1")
        data[k] = ((), float(v), {"units": unit, "long_name": FIT_NAMES[base] + extra})
    for flag in ("merged", "at_bound"):
        data[flag] = ((), int(res[flag]), {"units": "flag", "long_name": {
            "merged": "1: the two layers merge (beta_lower + beta_upper > 1.8 b), no plug",
            "at_bound": "1: a fitted parameter sits on its bound"}[flag]})
    return data


# Quantities whose reported error covers another realisation (chuteflow.fit.seed_variance)
ERROR_QUANTITIES = ("beta", "delta_10", "delta_e", "u_wall", "u_inf", "momentum_balance",
                    "budget_wall")
MIN_SEEDS_FOR_SEED_SE = 6   # fewer seeds: the between-seed scatter itself is too uncertain


def beta_vs_width(fits: list[xr.Dataset]) -> xr.Dataset:
    """The scenes' fits side by side against the bin width 2b (paper Fig. 6)."""
    fits = sorted(fits, key=lambda d: d.attrs["width"])
    widths = np.array([f.attrs["width"] for f in fits])
    get = lambda k: np.array([float(f[k]) for f in fits])  # noqa: E731
    return xr.Dataset(
        {
            "beta": var(get("beta"), ("width",), "d", "shear-zone thickness"),
            "beta_lo": var(get("beta_lo"), ("width",), "d", "2.5% bootstrap bound of beta"),
            "beta_hi": var(get("beta_hi"), ("width",), "d", "97.5% bootstrap bound of beta"),
            "beta_se": var(get("beta_se"), ("width",), "d", "bootstrap sd of beta"),
            "delta_10": var(get("delta_10"), ("width",), "d",
                            "shape-free layer width: defect (U_max - u)/(U_max - u_wall) at 10%"),
            "delta_10_se": var(get("delta_10_se"), ("width",), "d", "bootstrap sd of delta_10"),
            "delta_e": var(get("delta_e"), ("width",), "d",
                           "shape-free layer width: defect (U_max - u)/(U_max - u_wall) at 1/e"),
            "delta_e_se": var(get("delta_e_se"), ("width",), "d", "bootstrap sd of delta_e"),
            "u_inf": var(get("u_inf"), ("width",), "1", "plug velocity over plate speed"),
            "u_inf_se": var(get("u_inf_se"), ("width",), "1", "bootstrap sd of u_inf"),
            "u_wall": var(0.5 * (get("u_wall_lower") + get("u_wall_upper")), ("width",), "1",
                          "wall slip velocity over plate speed"),
            "u_wall_se": var(0.5 * np.hypot(get("u_wall_lower_se"), get("u_wall_upper_se")),
                             ("width",), "1", "bootstrap sd of u_wall (walls independent)"),
            **{f"{q}_{k}": var(get(f"{q}_{k}") if q != "budget_wall" else
                               np.array([float(f[f"{q}_{k}"]) if f"{q}_{k}" in f else np.nan
                                         for f in fits]),   # (fits from before it had one)
                               ("width",), "1" if q in
                               ("u_wall", "u_inf", "momentum_balance", "budget_wall") else "d",
                               f"{q}: {what}")
               for q in ERROR_QUANTITIES for k, what in (
                   ("err", "reported standard error (largest of bootstrap, seeds, model)"),
                   ("se_seeds", "between-seed standard error (>= 6 seeds)"),
                   ("se_model", "standard error from the seed-level variance model"))},
            "momentum_balance": var(get("momentum_balance"), ("width",), "1",
                                    "signed momentum balance (d tau/dy)/cos theta - 1"),
            **{k: var(get(k) if all(k in f for f in fits) else np.full(len(fits), np.nan),
                      ("width",), "1", what) for k, what in (
                ("budget_wall", "band budget: wall force over the band's weight (-1: uniform)"),
                ("budget_wall_se", "standard error of budget_wall"),
                ("band_sigma_x_change", "sigma_x at the band's lower cut over its upper, - 1"),
                ("band_sigma_x_change_se", "standard error of band_sigma_x_change"))},
            "chi2_per_dof_noise": var(get("chi2_per_dof_noise"), ("width",), "1",
                                      "chi2/dof of the plug-parabola against the pooled noise"),
            "error_floor": var(get("error_floor"), ("width",), "1",
                               "error floor of the fit (chi2/dof = 1)"),
            **{f"beta_{w}": var(get(f"beta_{w}"), ("width",), "d",
                                f"beta with the {w} weighting") for w in WEIGHTINGS},
            "n_seeds": var(np.array([f.attrs["n_seeds"] for f in fits], np.int32), ("width",),
                           "1", "seeds of the fit"),
            "band_h_lo": var(np.array([float(f.attrs.get("band_h_lo", np.nan)) for f in fits]),
                             ("width",), "d", "the band's lower end above the plate"),
            "n_windows": var(np.array([f.attrs["n_windows"] for f in fits], np.int32),
                             ("width",), "1", "measured windows of all seeds"),
            "merged": var(get("merged").astype(int), ("width",), "flag", "1: layers merge"),
            "steady": var(get("profile_steady").astype(int), ("width",), "flag",
                          "1: the profile passed the flux condition (else unsteady)"),
        },
        coords={"width": var(widths, ("width",), "d", "bin width 2b")},
        attrs={"title": "shear-zone thickness against bin width (paper Fig. 6)"},
    )
