"""The fully developed column (chuteflow.engines.lammps.periodic_chute) run and reduced: its
window profiles in a netCDF file, and the quantities the lid scene is compared on
(beta, delta_10, wall slip, plug velocity, stresses, the walls' stress ratio).

This is the study-level form of the scene (studies/periodic/): its runs do not yet pass
through the pipeline's profile stage, so their reduction is this module's own binning
(1 d bins, mass-weighted velocity, per-grain contact stress), not the kernel
coarse-graining of chuteflow.profile.coarse.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.io import provenance, scalar, var, write_dataset
from ..core.stats import se_of_mean

STRESS = "rho_s g d"


def column_name(cell: dict) -> str:
    """A cell's file name: width, period, plate speed, the walls' contact friction (only
    where a cell sets `wall_friction_deg`) and seed."""
    wall = f"_wf{cell['wall_friction_deg']:g}" if "wall_friction_deg" in cell else ""
    return (f"w{cell['width']:g}_L{cell['length']:g}_V{cell.get('plate_speed', 0.05):g}"
            f"{wall}_s{cell['seed']}")


def column_args(cell: dict) -> dict:
    """PeriodicColumn's arguments from a series cell: `wall_friction_deg` (the grain-rod
    contact friction angle, as the lid scene's `physics.wall_friction_angle_deg`) becomes
    the coefficient `wall_friction`."""
    args = {k: v for k, v in cell.items() if k != "wall_friction_deg"}
    if "wall_friction_deg" in cell:
        args["wall_friction"] = math.tan(math.radians(float(cell["wall_friction_deg"])))
    return args


def run_column(cell: dict, contact: dict, path, progress=None) -> xr.Dataset:
    """Run one periodic column and write its window profiles and control history."""
    from ..engines.lammps.library import run_closed
    from ..engines.lammps.periodic_chute import PeriodicColumn, PeriodicColumnRun

    spec, _, out, seconds = run_closed(PeriodicColumn, PeriodicColumnRun, column_args(cell),
                                       contact, progress)
    w2, hist = ("window", "y"), out["history"]
    ds = xr.Dataset({
        "u_window": var(out["u"], w2, "1", "velocity relative to the walls, in V"),
        "sigma_x_window": var(out["sigma_x"], w2, STRESS, "normal stress along the flow"),
        "sigma_y_window": var(out["sigma_y"], w2, STRESS, "normal stress across the flow"),
        "tau_window": var(out["tau"], w2, STRESS, "shear stress"),
        "C_window": var(out["C"], w2, "1", "solid area fraction"),
        "servo_sigma_w": var(hist["sigma_w"], ("sample",), STRESS, "walls' normal stress"),
        "drag_over_weight": var(hist["drag_over_weight"], ("sample",), "1",
                                "the rods' drag along x over the column's weight"),
        "gap": var(hist["gap"], ("sample",), "d", "distance between the rod rows' inner edges"),
        "travel": var(hist["travel"], ("sample",), "d", "wall travel relative to the grains"),
        "settle_samples": scalar(out["n_settle"], "1", "samples before the measurement"),
        "n_grains": scalar(out["n_grains"], "1", "grains in the period"),
    }, coords={"y": var(out["y"], ("y",), "d", "position across the channel (bin centre)")},
        attrs={"width": spec.width, "half_width": spec.half_width, "length": spec.length,
               "plate_speed": spec.plate_speed, "column": "periodic",
               "wall_friction": spec.wall_friction})
    ds.attrs.update(provenance("periodic_column", {"cell": cell, "contact": contact},
                               seconds,
                               stepping_seconds=float(out["wall_seconds"])))
    write_dataset(ds, path)
    return ds


def summary(runs: list[xr.Dataset]) -> dict:
    """One width's runs (seeds): per-seed beta, delta_10, u_wall, U_inf, the walls' stress
    ratio and sigma_y, their means and seed-level standard errors (windows of a seed
    averaged first: the seed is the independent unit)."""
    from ..fit.fits import FitError, defect_widths, fit_shear_zone

    per = {k: [] for k in ("beta", "delta_10", "u_wall", "u_inf", "mu_wall", "sigma_y",
                           "sigma_x", "drag_over_weight")}
    for ds in runs:
        b = float(ds.attrs["half_width"])
        y = ds["y"].values
        u = ds["u_window"].values.mean(axis=0)
        try:
            f = fit_shear_zone(y, u, b)
        except FitError:
            continue
        per["beta"].append(f["beta"])
        per["u_wall"].append(0.5 * (f["u_wall_lower"] + f["u_wall_upper"]))
        per["u_inf"].append(f["u_inf"])
        per["delta_10"].append(defect_widths(y, u, b)["delta_10"])
        tau = np.abs(ds["tau_window"].values.mean(axis=0))
        P = 0.5 * (ds["sigma_x_window"].values + ds["sigma_y_window"].values).mean(axis=0)
        per["mu_wall"].append(float(0.5 * (tau[0] / P[0] + tau[-1] / P[-1])))
        core = np.abs(y) < 0.5 * b
        per["sigma_y"].append(float(ds["sigma_y_window"].values.mean(axis=0)[core].mean()))
        per["sigma_x"].append(float(ds["sigma_x_window"].values.mean(axis=0)[core].mean()))
        meas = ds["travel"].values > ds["travel"].values[int(ds["settle_samples"]) - 1]
        per["drag_over_weight"].append(float(ds["drag_over_weight"].values[meas].mean()))
    out = {"seeds": len(per["beta"])}
    for k, v in per.items():
        v = np.asarray(v, float)
        out[k] = float(v.mean()) if len(v) else math.nan
        out[f"{k}_se"] = se_of_mean(v) if len(v) > 1 else math.nan
        out[f"{k}_per_seed"] = v.tolist()
    return out
