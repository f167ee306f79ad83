"""What a scene's fit file reports beside the fit itself: every quantity's errors (the
bootstrap's, the between-seed one, the seed-level variance model's and the reported one,
the largest: chuteflow.fit.seed_variance), the band's uniformity and budget, and the fit
dataset of results/fits/{group}.nc."""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.stats import seed_se
from . import seed_variance as errors
from .fits import ERROR_QUANTITIES, MIN_SEEDS_FOR_SEED_SE, fit_profile, fit_variables

BAND_ATTRS = ("band_h_lo", "band_h_hi", "column")   # where the band sat (Fig. 6 says so)


def fit_dataset(prof, res: dict, p: dict, seed_variance=None, group: str = "") -> xr.Dataset:
    """A scene's fit (results/fits/{group}.nc): the fit result `res` of its profile
    `prof`, the errors of every quantity (_error_model_variables, with the seed-level
    variance dataset `seed_variance` if any) and whether the profile was steady."""
    b, tilt = float(prof.attrs["half_width"]), float(prof.attrs["tilt_deg"])
    data = fit_variables(res)
    data.update(_error_model_variables(prof, res, p, seed_variance))
    data["profile_steady"] = ((), int(prof["flux_check"]), {"units": "flag", "long_name":
                              "1: the profile passed the flux condition eq. 1 (else unsteady)"})
    seeds = data.pop("_seeds")
    return xr.Dataset(data, coords={"seed": ("seed", seeds, {"units": "1", "long_name":
                                                             "seed of the run"})},
                      attrs={"title": f"shear-zone fit {prof.attrs['title']}",
                             "half_width": b, "width": 2 * b, "tilt_deg": tilt,
                             "variant": prof.attrs["variant"], "group": group,
                             "weighting": res["weighting"],
                             "n_seeds": len(np.unique(prof["seed"].values)),
                             "n_windows": int(prof.sizes["window"]),
                             **{k: v for k, v in prof.attrs.items()
                                if k.startswith("precision_") or k in BAND_ATTRS}})




def _error_model_variables(prof, res: dict, p: dict, var_ds=None) -> dict:
    """Per-seed values, and for every quantity of ERROR_QUANTITIES its errors: the
    bootstrap's, the between-seed standard error (>= 6 seeds), the seed-level variance
    model's (`var_ds`, the dataset of fit.seed_variance, for runs of few seeds) and the
    reported one, the largest."""
    b = float(prof.attrs["half_width"])
    vals = errors.per_seed_values(prof, p, float(prof.attrs.get("wall_exclusion", 2.0)),
                                  jackknife=False)
    n = len(vals["seed"])
    m = prof.sizes["window"] / n
    res = dict(res, u_wall=0.5 * (res["u_wall_lower"] + res["u_wall_upper"]),
               u_wall_se=0.5 * math.hypot(res["u_wall_lower_se"], res["u_wall_upper_se"]),
               momentum_balance=float(prof["momentum_balance"]),
               momentum_balance_se=float(prof["momentum_balance_se"]))
    if "budget_wall" in prof:
        res.update(budget_wall=float(prof["budget_wall"]),
                   budget_wall_se=float(prof["budget_wall_se"]))
    unit = {"u_wall": "1", "u_inf": "1", "momentum_balance": "1", "budget_wall": "1"}
    out = {"_seeds": np.array(vals["seed"], np.int32)}
    for q in (q for q in ERROR_QUANTITIES if q != "budget_wall" or q in res):
        u = unit.get(q, "d")
        per = np.array(vals[q], float)
        se_seeds = (float(np.nanstd(per, ddof=1) / math.sqrt(np.isfinite(per).sum()))
                    if n >= MIN_SEEDS_FOR_SEED_SE else math.nan)
        se_model = errors.model_se_for(var_ds, 2 * b, q, n, m)
        err = float(np.nanmax([res[q + "_se"], se_seeds, se_model]))
        out[f"{q}_per_seed"] = (("seed",), per, {"units": u, "long_name":
                                f"{q} of each seed's own window-mean profile"})
        out[f"{q}_se_seeds"] = ((), se_seeds, {"units": u, "long_name": f"between-seed "
                                f"standard error of {q} (>= {MIN_SEEDS_FOR_SEED_SE} seeds)"})
        out[f"{q}_se_model"] = ((), se_model, {"units": u, "long_name": f"standard error of "
                                f"{q} implied by the seed-level variance (fit.seed_variance)"})
        out[f"{q}_err"] = ((), err, {"units": u, "long_name": f"reported standard error of "
                           f"{q}: the largest of bootstrap, between-seed and variance model"})
        if q == "momentum_balance":
            out[q] = ((), res[q], {"units": u, "long_name": "signed momentum balance "
                                   "(d tau/dy)/cos theta - 1 (from the profile)"})
            out[q + "_se"] = ((), res[q + "_se"], {"units": u, "long_name":
                                                   "standard error of momentum_balance (profile)"})
    out.update(_band_variables(prof))
    return out


def _band_variables(prof) -> dict:
    """The band along the flow: sigma_x at its lower over its upper cut (per window, errors
    from seeds) and its force budget, as the profile has them."""
    out = {}
    if "cut_sigma_x_lower_window" in prof:
        # uniformity of the band along the flow: sigma_x at its lower (plate-side) cut over
        # its upper cut, minus 1 (0 in a uniform band), per window, errors from seeds
        lo, up = prof["cut_sigma_x_lower_window"].values, prof["cut_sigma_x_upper_window"].values
        change = lo / up - 1.0
        se = float(seed_se(change, prof["seed"].values)[0])
        out["band_sigma_x_change"] = ((), float(change.mean()), {"units": "1", "long_name":
                                      "sigma_x at the band's lower cut over its upper cut, - 1"})
        out["band_sigma_x_change_se"] = ((), se, {"units": "1", "long_name":
                                         "standard error of band_sigma_x_change (seeds)"})
    for key in ("budget_wall", "budget_closure", "budget_upper", "budget_lower"):
        if key in prof:
            out[key] = ((), float(prof[key]), {"units": "1",
                        "long_name": prof[key].attrs["long_name"]})
            out[key + "_se"] = ((), float(prof[key + "_se"]), {"units": "1",
                                "long_name": "standard error of " + key})
    return out


REPORTED = ("beta", "delta_10", "u_wall", "u_inf", "momentum_balance")


def reported_values(prof, p: dict, var_ds=None, quantities=REPORTED) -> dict:
    """{quantity: (value, reported error)} of a profile as its fit file would report them
    (the error model's errors, with the seed-level variance `var_ds`); u_wall is the mean
    of both walls.  For studies that compare profiles without writing fit files."""
    res = fit_profile(prof, p)
    vals = _error_model_variables(prof, res, p, var_ds)
    out = {}
    for q in quantities:
        if q == "momentum_balance":
            v = float(vals[q][1])
        elif q == "u_wall":
            v = 0.5 * (res["u_wall_lower"] + res["u_wall_upper"])
        else:
            v = float(res[q])
        out[q] = (v, float(vals[f"{q}_err"][1]))
    return out
