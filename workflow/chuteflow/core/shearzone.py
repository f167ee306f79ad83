"""The plug-plus-parabolic-layers profile and its fit (paper section III).

    u(y) = U_inf - (U_s/2) (|y| - b + beta)^2 [1 + sgn(|y| - b + beta)]

Pure numerics shared by the fit stage (chuteflow.fit.fits) and by the DEM runs that measure
until a stated precision of beta (chuteflow.simulate): kept apart so that the fit stage's
I/O never reruns a simulation.
"""
from __future__ import annotations

import numpy as np

from . import lsq


class FitError(RuntimeError):
    pass


def plug_parabola(y, half_width, u_inf, us_lo, beta_lo, us_up=None, beta_up=None):
    us_up = us_lo if us_up is None else us_up
    beta_up = beta_lo if beta_up is None else beta_up
    y = np.asarray(y, float)
    b = half_width
    d_up = np.clip(y - b + beta_up, 0, None)
    d_lo = np.clip(-y - b + beta_lo, 0, None)
    return u_inf - us_up * d_up ** 2 - us_lo * d_lo ** 2


def fit_shear_zone(y, u, half_width, u_se=None, symmetric=True, n_starts=8):
    """Fit the paper's plug-parabola profile; returns beta, U_inf, U_s (per wall if not
    symmetric), the wall velocity, and flags.

    beta is bounded to (0.05, 2b]; a beta above 0.9 b means the two layers merge
    (no plug left, as at 2b = 10 in the paper) and is flagged `merged`; a fit that
    sits on a bound or fails to converge is flagged, never returned silently.
    """
    y = np.asarray(y, float)
    u = np.asarray(u, float)
    b = float(half_width)
    se = np.ones_like(u) if u_se is None else np.maximum(np.asarray(u_se, float), lsq.SE_FLOOR)
    ok = np.isfinite(u) & np.isfinite(se)
    if ok.sum() < (4 if symmetric else 6):
        raise FitError(f"fit_shear_zone: only {int(ok.sum())} finite points across 2b = {2*b:g}")
    y, u, se = y[ok], u[ok], se[ok]

    def model(th):
        if symmetric:
            return plug_parabola(y, b, th[0], th[1], th[2])
        return plug_parabola(y, b, th[0], th[1], th[2], th[3], th[4])

    def resid(th):
        return (model(th) - u) / se

    umax = float(np.nanmax(u))
    lo = [0.0, 0.0, 0.05] + ([0.0, 0.05] if not symmetric else [])
    hi = [3.0 * max(umax, 1.0), 10.0, 2 * b] + ([10.0, 2 * b] if not symmetric else [])
    starts = []
    for beta0 in np.linspace(0.15, 1.6, n_starts) * b:
        us0 = max(umax - float(np.nanmin(u)), 0.05) / beta0 ** 2
        starts.append([umax, min(us0, 9.9), beta0]
                      + ([min(us0, 9.9), beta0] if not symmetric else []))
    best = lsq.multistart(resid, starts, lo, hi)
    if best is None:
        raise FitError("fit_shear_zone: no start converged")
    th = best.x
    dof = max(1, len(u) - len(th))
    res = {"u_inf": float(th[0]), "us": float(th[1]), "beta": float(th[2]),
           "chi2_per_dof": float(2 * best.cost / dof)}
    if symmetric:
        res.update(beta_lower=res["beta"], beta_upper=res["beta"], us_lower=res["us"],
                   us_upper=res["us"])
    else:
        res.update(beta_lower=float(th[2]), us_lower=float(th[1]),
                   beta_upper=float(th[4]), us_upper=float(th[3]))
        res["beta"] = 0.5 * (res["beta_lower"] + res["beta_upper"])
    res["u_wall_lower"] = res["u_inf"] - res["us_lower"] * res["beta_lower"] ** 2
    res["u_wall_upper"] = res["u_inf"] - res["us_upper"] * res["beta_upper"] ** 2
    res["merged"] = bool(res["beta_lower"] + res["beta_upper"] > 1.8 * b)
    res["at_bound"] = lsq.at_bound(th, lo, hi)
    res["rms"] = float(np.sqrt(np.mean((model(th) - u) ** 2)))
    return res
