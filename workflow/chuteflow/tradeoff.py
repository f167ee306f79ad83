"""Speed against accuracy: one study point = the default settings with some overrides.

Each point runs pack -> simulate -> profile -> fit for one scene in-process and records
its cost (DEM wall time, grain-steps/s) and its accuracy against the study's reference
point of the same width (beta error, rms error of u(y)), plus the flux-condition error,
overlaps, inertial number and momentum balance.  A point that a guard stops (blow-up,
overlap, no flow, never steady) is recorded as failed with the guard's message: that is
how the study maps the boundary of the safe region.
"""
from __future__ import annotations

import copy
import json
import math
import sys
import time

import numpy as np
import xarray as xr

from . import dem, fits, pack, profile, simulate
from .io import open_dataset, provenance, var, write_dataset
from .scene import Scene

SECTIONS = ("physics", "pack", "simulate", "profile")


def apply_overrides(cfg: dict, overrides: dict) -> dict:
    """Copy of the config sections with dotted-key overrides, e.g. simulate.numerics.dt."""
    out = {k: copy.deepcopy(cfg[k]) for k in SECTIONS}
    for key, value in overrides.items():
        parts = key.split(".")
        if parts[0] not in out:
            raise KeyError(f"tradeoff override {key!r}: first part must be one of {SECTIONS}")
        d = out[parts[0]]
        for p in parts[1:-1]:
            d = d[p]
        if parts[-1] not in d:
            raise KeyError(f"tradeoff override {key!r}: no such key in config section")
        d[parts[-1]] = value
    return out


def run_point(point: dict, cfg: dict, log=sys.stderr) -> xr.Dataset:
    name = point["name"]
    c = apply_overrides(cfg, point.get("overrides", {}))
    sc = Scene(point["width"], point.get("tilt_deg", 0.0), point.get("seed", 1), "free",
               point.get("column", "lid"))
    metrics = {"failed": 0, "dem_seconds": math.nan, "grain_steps_per_second": math.nan,
               "beta": math.nan, "beta_se": math.nan, "u_wall": math.nan, "flux_error": math.nan,
               "overlap_max": math.nan, "overlap_mean": math.nan, "inertial_number": math.nan,
               "momentum_balance_error": math.nan, "n_grains": 0, "steady_travel": math.nan,
               "total_travel": math.nan}
    message = ""
    b = sc.half_width
    u = np.full(int(round(2 * b / c["profile"]["bin_width"])), np.nan)
    try:
        pk = pack.make_packing(sc, c["pack"], c["physics"], log)
        t0 = time.perf_counter()
        run = simulate.run_scene(sc, pk, c["physics"], c["simulate"], log)
        metrics["dem_seconds"] = time.perf_counter() - t0
        metrics.update(grain_steps_per_second=run.attrs["grain_steps_per_second"],
                       overlap_max=float(run["overlap_max"].max()),
                       overlap_mean=float(run["overlap_mean"].mean()),
                       inertial_number=run.attrs["inertial_number"],
                       n_grains=int(run.attrs["n_grains"]),
                       steady_travel=run.attrs["steady_travel"],
                       total_travel=run.attrs["total_travel"])
        per = profile.coarse_grain_run(run, c["profile"])
        prof = profile.combine([per], [sc.seed], [dict(run.attrs)], c["profile"])
        u = prof["u"].values
        metrics["flux_error"] = abs(float(prof["flux"]) - 1.0)
        metrics["momentum_balance_error"] = float(prof["momentum_balance_error"])
        r = fits.bootstrap_fit(prof["y_bin"].values, prof["u_window"].values, b,
                               prof["seed"].values, sc.tilt_deg == 0, 100, 0)
        metrics.update(beta=r["beta"], beta_se=r["beta_se"],
                       u_wall=0.5 * (r["u_wall_lower"] + r["u_wall_upper"]))
    except (dem.DEMError, profile.ProfileError, fits.FitError) as exc:
        metrics["failed"] = 1
        message = f"{type(exc).__name__}: {exc}"
        print(f"[tradeoff {name}] failed: {message}", file=log, flush=True)
    yb = -b + c["profile"]["bin_width"] * (np.arange(len(u)) + 0.5)
    units = {"dem_seconds": "s", "grain_steps_per_second": "1/s", "beta": "d", "beta_se": "d",
             "steady_travel": "d", "total_travel": "d"}
    ds = xr.Dataset(
        {k: ((), float(v), {"units": units.get(k, "1"), "long_name": k.replace("_", " ")})
         for k, v in metrics.items()},
        attrs={"title": f"tradeoff point {name}", "point": name, "width": sc.width,
               "tilt_deg": sc.tilt_deg, "failure": message,
               "overrides_json": json.dumps(point.get("overrides", {}), sort_keys=True)})
    ds["u"] = var(u, ("y_bin",), "1", "velocity profile u(y)")
    ds = ds.assign_coords(y_bin=var(yb, ("y_bin",), "d", "bin centre"))
    return ds


def summarise(points: list[xr.Dataset], study: dict) -> xr.Dataset:
    """Errors against the reference point of each width; Pareto flags (cost vs error)."""
    names = [p.attrs["point"] for p in points]
    ref_name = study["reference"]
    key = lambda p: (float(p.attrs["width"]), float(p.attrs["tilt_deg"]))  # noqa: E731
    refs = {key(p): p for p in points if p.attrs["point"] == ref_name}
    if not refs:
        raise ValueError(f"tradeoff: reference point {ref_name!r} is not among the points")
    # one reference per scene (width, tilt): the point named reference, or `<reference>_...`
    for p in points:
        if p.attrs["point"].startswith(ref_name + "_"):
            refs[key(p)] = p
    cols = {k: [] for k in ("beta_error", "u_rms_error", "cost")}
    for p in points:
        ref = refs.get(key(p))
        ok = ref is not None and not int(p["failed"]) and not int(ref["failed"])
        cols["beta_error"].append(abs(float(p["beta"]) - float(ref["beta"])) if ok else math.nan)
        cols["u_rms_error"].append(float(np.sqrt(np.nanmean((p["u"].values - ref["u"].values) ** 2)))
                                   if ok and p.sizes["y_bin"] == ref.sizes["y_bin"] else math.nan)
        cols["cost"].append(float(p["dem_seconds"]))
    scal = [k for k in points[0].data_vars if points[0][k].ndim == 0]
    data = {k: var(np.array([float(p[k]) for p in points]), ("point",), points[0][k].attrs["units"],
                   points[0][k].attrs["long_name"]) for k in scal}
    data["beta_error"] = var(np.array(cols["beta_error"]), ("point",), "d",
                             "|beta - beta_reference| for the same width and tilt")
    data["u_rms_error"] = var(np.array(cols["u_rms_error"]), ("point",), "1",
                              "rms of u(y) - u_reference(y)")
    data["width"] = var(np.array([float(p.attrs["width"]) for p in points]), ("point",), "d",
                        "bin width 2b")
    cost = np.array(cols["cost"])
    err = np.array(cols["u_rms_error"])
    width = np.array([float(p.attrs["width"]) for p in points])
    pareto = np.zeros(len(points), int)
    for i in range(len(points)):
        if not np.isfinite(cost[i]) or not np.isfinite(err[i]):
            continue
        dominated = np.any((cost <= cost[i]) & (err <= err[i]) & ((cost < cost[i]) | (err < err[i]))
                           & (width == width[i]))
        pareto[i] = int(not dominated)
    data["pareto"] = var(pareto, ("point",), "1", "1: not dominated in (DEM time, u error)")
    ds = xr.Dataset(data, coords={"point": var(np.array(names), ("point",), "1", "study point")},
                    attrs={"title": "speed against accuracy", "reference": ref_name,
                           "failures_json": json.dumps(
                               {p.attrs["point"]: p.attrs["failure"] for p in points
                                if p.attrs["failure"]})})
    return ds


def run_point_io(point_name: str, cfg: dict, out_path: str, log=sys.stderr):
    t0 = time.perf_counter()
    study = cfg["tradeoff"]
    point = next(p for p in study["points"] if p["name"] == point_name)
    ds = run_point(point, cfg, log)
    ds.attrs.update(provenance("tradeoff", cfg, time.perf_counter() - t0, point=point))
    write_dataset(ds, out_path)


def summarise_io(paths: list[str], cfg: dict, out_path: str):
    t0 = time.perf_counter()
    pts = [open_dataset(p, stage="tradeoff") for p in paths]
    ds = summarise(pts, cfg["tradeoff"])
    ds.attrs.update(provenance("tradeoff", cfg, time.perf_counter() - t0))
    write_dataset(ds, out_path)
