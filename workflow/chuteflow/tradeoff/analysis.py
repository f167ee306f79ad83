"""Speed against accuracy: one study point = the default settings with some overrides.

A point is run in two steps, so that points differing only in how the data are analysed
share one DEM run:

1. `run_dem` packs and simulates one (point, seed) with the point's physics/pack/simulate
   overrides and records its cost.  Points whose DEM settings are equal (a kernel-width
   point and the default, or a "2 seeds" point and a "6 seeds" point) use the same run
   file: `run_source` names it after the first point in the study that needs it.
2. `analyse_point` coarse-grains and fits the point's seeds with its profile overrides,
   optionally keeping only the first `windows` measured windows of each seed (plate travel
   used for averaging; its cost is then prorated by plate travel).

A point records its cost (DEM wall time of all its seeds, grain-steps/s) and accuracy
against the study's reference point of the same scene (beta error, rms error of u(y)),
plus the flux-condition error, overlaps, inertial number and momentum balance.  A run
that a guard stops (blow-up, overlap, no flow, never steady) is recorded as failed with
the guard's message: that is how the study maps the boundary of the safe region.
"""
from __future__ import annotations

import json
import math
import sys
import time

import numpy as np
import xarray as xr

from ..core.io import open_dataset, provenance, unit_of, var, write_dataset
from ..engines import pymunk as dem
from ..fit import fits
from ..profile import coarse as profile
from .points import (  # noqa: F401  (the study's point helpers, re-exported)
    DEM_SECTIONS,
    SECTIONS,
    apply_overrides,
    dem_overrides,
    point_named,
    point_seeds,
    run_source,
    split_run_id,
)

METRIC_UNITS = {"beta_window_trend": "d", "beta_window_trend_se": "d", "wall_drift": "d",
                "dem_seconds": "s", "grain_steps_per_second": "s-1", "beta": "d", "beta_se": "d",
                "beta_seed_sd": "d", "delta_10": "d", "delta_10_se": "d", "delta_e": "d",
                "delta_e_se": "d", "steady_travel": "d", "total_travel": "d",
                "travel_used": "d", "beta_window_sd": "d", "failed": "flag"}


def _window_cost_fraction(run: xr.Dataset, n_used: int) -> float:
    """Fraction of the run's plate travel needed to reach the end of its n_used-th
    measured window (the run could have stopped there)."""
    ends = run["window_end"].values[run["window_steady"].values == 1]
    if n_used >= len(ends):
        return 1.0
    return float(ends[n_used - 1] / run.attrs["total_travel"])


def _window_betas(prof: xr.Dataset, b: float, symmetric: bool) -> np.ndarray:
    """beta of every single window's profile (NaN where a window alone cannot be fitted)."""
    out = []
    for u in prof["u_window"].values:
        try:
            out.append(fits.fit_shear_zone(prof["y_bin"].values, u, b, None, symmetric)["beta"])
        except fits.FitError:
            out.append(math.nan)
    return np.array(out, float)


def window_trend(x: np.ndarray, order: np.ndarray, seeds: np.ndarray) -> tuple[float, float]:
    """Slope of single-window values against their measured-window index (so per window
    of plate travel) within seeds, pooled (each seed's mean removed), with its standard
    error.  In a closed (lid) column the wall material drifts up through the band by
    (1 - u_wall) per unit travel and recirculates past the plate: a beta that depends on
    how much material has recirculated shows as a trend over the windows."""
    x, order, seeds = (np.asarray(a, float) for a in (x, order, seeds))
    ok = np.isfinite(x)
    x, order, seeds = x[ok], order[ok], seeds[ok]
    xs, ts = [], []
    for s_ in np.unique(seeds):
        m = seeds == s_
        if m.sum() >= 2:
            xs.append(x[m] - x[m].mean())
            ts.append(order[m] - order[m].mean())
    if not xs or sum(len(a) for a in xs) < 4:
        return math.nan, math.nan
    xc, tc = np.concatenate(xs), np.concatenate(ts)
    sxx = float(np.sum(tc * tc))
    if sxx == 0:
        return math.nan, math.nan
    slope = float(np.sum(tc * xc) / sxx)
    dof = len(xc) - len(xs) - 1
    resid = xc - slope * tc
    return slope, (float(math.sqrt(np.sum(resid ** 2) / max(dof, 1) / sxx)))


def _lag1(x: np.ndarray, seeds: np.ndarray) -> float:
    """Lag-1 autocorrelation of consecutive windows of the same seed (pooled): near 0 means
    windows 10 d apart are independent samples of the shear zone."""
    pairs = [(x[i], x[i + 1]) for i in range(len(x) - 1)
             if seeds[i] == seeds[i + 1] and np.isfinite(x[i]) and np.isfinite(x[i + 1])]
    if len(pairs) < 4:
        return math.nan
    a = np.array(pairs)
    mu = np.nanmean(x)
    return float(np.mean((a[:, 0] - mu) * (a[:, 1] - mu)) / np.nanvar(x))


def _per_seed(runs, c, keep, b, symmetric):
    """Each seed's profile (its first `keep` measured windows), prorated DEM cost and
    beta; the plate travel used in all."""
    per, attrs, seeds, per_seed_beta, cost = [], [], [], [], []
    travel_used = 0.0
    for r in runs:
        pr = profile.coarse_grain_run(r, c)
        n_used = pr.sizes["window"] if keep is None else min(int(keep), pr.sizes["window"])
        pr = pr.isel(window=slice(0, n_used))
        cost.append(float(r.attrs["dem_seconds"]) * _window_cost_fraction(r, n_used))
        travel_used += n_used * float(r.attrs["window_travel"])
        per.append(pr)
        attrs.append(dict(r.attrs))
        seeds.append(int(r.attrs["seed"]))
        # per-seed beta weighted by window standard errors, as the production fit was when
        # the trade study ran (it is equal weights now, fitweights): the weighting alone moves
        # beta by a few tenths of d, so every beta of the study uses this one
        uw = pr["u_window"].values
        one = fits.fit_shear_zone(pr["y_bin"].values, np.nanmean(uw, 0), b,
                                  fits.window_se(uw), symmetric)
        per_seed_beta.append(one["beta"])
    return per, attrs, seeds, per_seed_beta, cost, travel_used


# every metric of a point's record, NaN until measured (and on a failed point)
POINT_METRICS = (
    "dem_seconds", "grain_steps_per_second", "beta", "beta_se", "beta_seed_sd", "u_wall",
    "flux_error", "overlap_max", "overlap_mean", "inertial_number",
    "momentum_balance_error", "steady_travel", "total_travel", "travel_used",
    "beta_window_sd", "beta_window_lag1", "momentum_balance", "momentum_balance_se",
    "delta_10", "delta_10_se", "delta_e", "delta_e_se", "u_inf", "u_wall_se",
    "lid_k_mu_eff", "beta_window_trend", "beta_window_trend_se", "wall_drift")


def _point_profile(runs, c, keep, b, symmetric):
    """The point's combined profile from its seeds' windows, with what the metrics need."""
    per, attrs, seeds, per_seed_beta, cost, travel_used = _per_seed(runs, c, keep, b, symmetric)
    prof = profile.combine(per, seeds, attrs, c)
    return prof, attrs, per_seed_beta, cost, travel_used, _window_betas(prof, b, symmetric)


def _fit_metrics(prof, runs, attrs, per_seed_beta, cost, travel_used, beta_window, b,
                 symmetric, n_boot, boot_seed) -> dict:
    """The point's cost, its run checks and its fit (bootstrap over seeds, then windows)."""
    rr = fits.bootstrap_fit(prof["y_bin"].values, prof["u_window"].values, b,
                            prof["seed"].values, symmetric, n_boot, boot_seed)
    return dict(
        dem_seconds=float(sum(cost)), travel_used=travel_used,
        grain_steps_per_second=float(np.mean([a["grain_steps_per_second"] for a in attrs])),
        overlap_max=float(max(float(r["overlap_max"].max()) for r in runs)),
        overlap_mean=float(np.mean([float(r["overlap_mean"].mean()) for r in runs])),
        inertial_number=float(np.mean([a["inertial_number"] for a in attrs])),
        n_grains=int(attrs[0]["n_grains"]),
        steady_travel=float(np.mean([a["steady_travel"] for a in attrs])),
        total_travel=float(np.sum([a["total_travel"] for a in attrs])),
        flux_error=abs(float(prof["flux"]) - 1.0),
        momentum_balance_error=float(prof["momentum_balance_error"]),
        momentum_balance=float(prof["momentum_balance"]),
        momentum_balance_se=float(prof["momentum_balance_se"]),
        delta_10=rr["delta_10"], delta_10_se=rr["delta_10_se"],
        delta_e=rr["delta_e"], delta_e_se=rr["delta_e_se"], u_inf=rr["u_inf"],
        u_wall_se=0.5 * math.hypot(rr["u_wall_lower_se"], rr["u_wall_upper_se"]),
        lid_k_mu_eff=float(np.mean([a.get("lid_k_mu_eff", math.nan) for a in attrs])),
        # how far the wall material has drifted up relative to the band by the run's
        # end (closed columns recirculate it), in d, mean over seeds
        wall_drift=(1.0 - 0.5 * (rr["u_wall_lower"] + rr["u_wall_upper"]))
        * float(np.mean([a["total_travel"] for a in attrs])),
        beta=rr["beta"], beta_se=rr["beta_se"],
        beta_seed_sd=float(np.std(per_seed_beta, ddof=1)) if len(runs) > 1 else math.nan,
        u_wall=0.5 * (rr["u_wall_lower"] + rr["u_wall_upper"]),
        n_windows=int(prof.sizes["window"]),
        beta_window_sd=float(np.nanstd(beta_window, ddof=1)) if len(beta_window) > 1
        else math.nan,
        beta_window_lag1=_lag1(beta_window, prof["seed"].values))


def analyse_point(point: dict, runs: list[xr.Dataset], cfg: dict, n_boot: int = 200,
                  log=sys.stderr) -> xr.Dataset:
    """Coarse-grain and fit a point's runs (one per seed) into its study record."""
    name = point["name"]
    c = apply_overrides(cfg, point.get("overrides", {}), ("profile",))["profile"]
    boot_seed = int(cfg.get("fit", {}).get("bootstrap_seed", 0))  # as the production fits
    b = 0.5 * float(point["width"])
    symmetric = point.get("tilt_deg", 0.0) == 0
    metrics = dict.fromkeys(POINT_METRICS, math.nan)
    metrics.update(failed=0, n_grains=0, n_seeds=len(runs), n_windows=0)
    u = np.full(int(round(2 * b / c["bin_width"])), np.nan)
    failed = [r.attrs["failure"] for r in runs if int(r.attrs["failed"])]
    message = ""
    try:
        if failed:
            raise dem.DEMError(failed[0].split(": ", 1)[-1])
        prof, attrs, per_seed_beta, cost, travel_used, beta_window = _point_profile(
            runs, c, point.get("windows"), b, symmetric)
        u = prof["u"].values   # kept when the fit below fails
        metrics.update(_fit_metrics(prof, runs, attrs, per_seed_beta, cost, travel_used,
                                    beta_window, b, symmetric, n_boot, boot_seed))
        metrics["beta_window_trend"], metrics["beta_window_trend_se"] = window_trend(
            beta_window, prof["window"].values % profile.WINDOW_STRIDE, prof["seed"].values)
    except (dem.DEMError, profile.ProfileError, fits.FitError) as exc:
        metrics["failed"] = 1
        message = f"{type(exc).__name__}: {exc}"
        metrics["dem_seconds"] = float(sum(float(r.attrs["dem_seconds"]) for r in runs))
        print(f"[tradeoff {name}] failed: {message}", file=log, flush=True)
        per_seed_beta = [math.nan] * len(runs)
    return _point_record(point, runs, metrics, message, u, per_seed_beta, c["bin_width"], b)


def _point_record(point, runs, metrics, message, u, per_seed_beta, bin_width, b) -> xr.Dataset:
    """The point's study record: its metrics as scalars with units, u(y) and beta per seed."""
    name = point["name"]
    yb = -b + bin_width * (np.arange(len(u)) + 0.5)
    ds = xr.Dataset(
        {k: ((), float(v), {"units": METRIC_UNITS.get(k, "1"), "long_name": k.replace("_", " ")})
         for k, v in metrics.items()},
        attrs={"title": f"tradeoff point {name}", "point": name, "width": float(point["width"]),
               "tilt_deg": float(point.get("tilt_deg", 0.0)), "failure": message,
               "seeds": ",".join(str(int(r.attrs["seed"])) for r in runs),
               "overrides_json": json.dumps(point.get("overrides", {}), sort_keys=True)})
    ds["dem_seconds"].attrs["long_name"] = ("DEM wall time of all seeds on one core (prorated "
                                            "by plate travel when fewer windows are used)")
    ds["beta_se"].attrs["long_name"] = "bootstrap sd of beta (seeds, then windows within seeds)"
    ds["beta_seed_sd"].attrs["long_name"] = "sd of single-seed beta between the point's seeds"
    ds["beta_window_sd"].attrs["long_name"] = "sd of single-window beta over all windows"
    ds["beta_window_lag1"].attrs["long_name"] = ("lag-1 autocorrelation of single-window beta "
                                                 "within a seed (0: independent windows)")
    ds["u"] = var(u, ("y_bin",), "1", "velocity profile u(y)")
    ds["beta_seed"] = var(np.array(per_seed_beta, float), ("seed",), "d",
                          "beta fitted to each seed's mean profile alone")
    ds = ds.assign_coords(y_bin=var(yb, ("y_bin",), "d", "bin centre",
                                    bounds="y_bin_bounds"),
                          seed=var(np.array([int(r.attrs["seed"]) for r in runs]), ("seed",), "1",
                                   "seed"))
    return ds


def summarise(points: list[xr.Dataset], study: dict) -> xr.Dataset:
    """Errors against the reference point of each scene; Pareto flags (cost vs error)."""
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
    cols = {k: [] for k in ("beta_error", "beta_error_se", "u_rms_error", "cost")}
    for p in points:
        ref = refs.get(key(p))
        ok = ref is not None and not int(p["failed"]) and not int(ref["failed"])
        cols["beta_error"].append(abs(float(p["beta"]) - float(ref["beta"])) if ok else math.nan)
        # the reference is itself a finite sample: its error adds (zero for itself)
        cols["beta_error_se"].append(
            (0.0 if p is ref else math.hypot(float(p["beta_se"]), float(ref["beta_se"])))
            if ok else math.nan)
        cols["u_rms_error"].append(float(np.sqrt(np.nanmean((p["u"].values - ref["u"].values) ** 2)))
                                   if ok and p.sizes["y_bin"] == ref.sizes["y_bin"] else math.nan)
        cols["cost"].append(float(p["dem_seconds"]))
    scal = [k for k in points[0].data_vars if points[0][k].ndim == 0]
    data = {k: var(np.array([float(p[k]) for p in points]), ("point",), unit_of(points[0][k]),
                   points[0][k].attrs["long_name"]) for k in scal}
    data["beta_error"] = var(np.array(cols["beta_error"]), ("point",), "d",
                             "|beta - beta_reference| for the same width and tilt")
    data["beta_error_se"] = var(np.array(cols["beta_error_se"]), ("point",), "d",
                                "standard error of beta - beta_reference (both bootstraps)")
    data["u_rms_error"] = var(np.array(cols["u_rms_error"]), ("point",), "1",
                              "rms of u(y) - u_reference(y)")
    data["width"] = var(np.array([float(p.attrs["width"]) for p in points]), ("point",), "d",
                        "bin width 2b")
    data["reference_point"] = var(np.array([refs[key(p)].attrs["point"] if key(p) in refs else ""
                                            for p in points]), ("point",), "1",
                                  "the point this one's errors are measured against")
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
    data["pareto"] = var(pareto, ("point",), "flag", "1: not dominated in (DEM time, u error)")
    ds = xr.Dataset(data, coords={"point": var(np.array(names), ("point",), "1", "study point")},
                    attrs={"title": "speed against accuracy", "reference": ref_name,
                           "seeds_json": json.dumps({p.attrs["point"]: p.attrs["seeds"]
                                                     for p in points}),
                           "failures_json": json.dumps(
                               {p.attrs["point"]: p.attrs["failure"] for p in points
                                if p.attrs["failure"]})})
    return ds


def markdown_table(summary: xr.Dataset) -> str:
    """The study as a markdown table (one row per point), for the README and reviews."""
    seeds = json.loads(summary.attrs.get("seeds_json", "{}"))
    fails = json.loads(summary.attrs.get("failures_json", "{}"))
    rows = [("| point | 2b | seeds x windows | DEM s | β (d) ± se | vs reference (d) | rms u error "
             "| momentum balance | max overlap | I |"), "|" + "---|" * 10]
    f = lambda x, fmt: "—" if not np.isfinite(x) else format(x, fmt)  # noqa: E731
    for i, name in enumerate(summary["point"].values):
        g = lambda k, i=i: float(summary[k].values[i])  # noqa: E731
        name = str(name)
        n_seeds = len(seeds.get(name, "1").split(","))
        if g("failed"):
            msg = fails.get(name, "")
            # "DEMError: simulate <scene> (t=.., plate travel .. d): <guard> (<advice>)"
            why = msg.split("): ", 1)[-1].split(" (")[0].split("; ")[0][:90] if msg else "failed"
            rows.append(f"| {name} | {g('width'):g} | {n_seeds} x — | {f(g('dem_seconds'), '.0f')} "
                        f"| stopped: {why} | | | | | |")
            continue
        rows.append(
            f"| {name} | {g('width'):g} | {n_seeds} x {g('n_windows') / n_seeds:.0f} "
            f"| {f(g('dem_seconds'), '.0f')} | {f(g('beta'), '.2f')} ± {f(g('beta_se'), '.2f')} "
            f"| {f(g('beta_error'), '.2f')} ± {f(g('beta_error_se'), '.2f')} "
            f"| {f(g('u_rms_error'), '.3f')} | {f(g('momentum_balance_error'), '.3f')} "
            f"| {f(100 * g('overlap_max'), '.1f')}% | {f(g('inertial_number'), '.1e')} |")
    return "\n".join(rows)


# --- I/O edges ------------------------------------------------------------------
def analyse_point_io(point_name: str, run_paths: list[str], cfg: dict, out_path: str,
                     log=sys.stderr):
    t0 = time.perf_counter()
    point = point_named(cfg["tradeoff"]["points"], point_name)
    runs = [open_dataset(p, stage="tradeoff") for p in run_paths]
    ds = analyse_point(point, runs, cfg, cfg.get("fit", {}).get("n_boot", 200), log)
    ds.attrs.update(provenance("tradeoff", cfg, time.perf_counter() - t0, point=point,
                               runs=[str(p) for p in run_paths]))
    write_dataset(ds, out_path)


def summarise_io(paths: list[str], cfg: dict, out_path: str):
    t0 = time.perf_counter()
    pts = [open_dataset(p, stage="tradeoff") for p in paths]
    ds = summarise(pts, cfg["tradeoff"])
    ds.attrs.update(provenance("tradeoff", cfg, time.perf_counter() - t0))
    write_dataset(ds, out_path)
