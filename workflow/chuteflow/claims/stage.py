"""Claims table: the paper's statements against our results (results/summary.csv).

Inputs (netCDF only): beta_vs_width (fits), params and predictions (model), every
profile and fit, and the NGF predictions.  Output: one CSV row per claim with the
paper's value, ours, our uncertainty and a verdict.  Each claim is a small function
returning a `Claim` (or None where the scenes it needs were not simulated): the paper's
statements in chuteflow.claims.paper, checks of our own runs in chuteflow.claims.checks; the
paper's values, our tolerances and the verdicts in chuteflow.claims.verdicts.
"""
from __future__ import annotations

import csv

import numpy as np

from ..core.io import atomic_path, open_dataset
from .checks import (
    band_budget,
    excluded_runs,
    fluctuation_scaling,
    fluctuation_size,
    fluctuation_split,
    momentum_tilted,
    momentum_vertical,
    unsteady_profiles,
    yield_picture,
)
from .paper import (
    asymmetry,
    beta_blocked,
    beta_mean,
    concentration,
    flow_limit,
    model_beta,
    model_parameter,
    model_rms,
    ngf_comparison,
    reference_width,
    theory_asymmetry,
    validity_limit,
    wall_friction,
    wall_slip,
    width_trend,
)
from .verdicts import Claim, scene_key


# --- the table ------------------------------------------------------------------------------
def table(beta, par, pred, profs: list, fitsd: list, ng=None) -> list[Claim]:
    by = {scene_key(d): d for d in profs}
    fby = {scene_key(f): f for f in fitsd}
    ref_w = reference_width(profs)
    cal = [p for p in profs if p.attrs["variant"] == "free" and float(p.attrs["tilt_deg"]) == 0]
    rows = [beta_mean(beta),
            width_trend(beta, "beta", "plug-parabola beta", fitsd),
            width_trend(beta, "delta_10", "shape-free delta_10", fitsd),
            width_trend(beta, "delta_e", "shape-free delta_e", fitsd),
            model_parameter(par, "alpha", "alpha (fit at calibration scene)"),
            model_parameter(par, "dtau", "dtau (rho g d, fit at calibration scene)"),
            wall_slip(fby, ref_w, "free"), wall_slip(fby, ref_w, "blocked"),
            beta_blocked(fby, ref_w), *concentration(by, fby), *wall_friction(profs),
            asymmetry(fby, ref_w), momentum_vertical(profs, fby), band_budget(profs, fby),
            momentum_tilted(profs),
            excluded_runs(profs), unsteady_profiles(profs), validity_limit(par, pred),
            flow_limit(), fluctuation_size(cal, par), fluctuation_scaling(cal),
            fluctuation_split(cal), yield_picture(cal), model_rms(pred),
            model_beta(pred)]
    if ng is not None:
        rows += ngf_comparison(ng) + [theory_asymmetry(pred, ng)]
    return [r for r in rows if r is not None]


def write_csv(rows: list[Claim], path: str) -> None:
    with atomic_path(path) as tmp, open(tmp, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["claim", "paper", "ours", "uncertainty", "verdict"])
        for r in rows:
            wr.writerow([r.claim, r.paper, f"{r.ours:.4g}" if np.isfinite(r.ours) else "",
                         f"{r.uncertainty:.2g}" if np.isfinite(r.uncertainty) else "",
                         r.verdict])


def make(inp: dict, outputs: list, cfg: dict) -> None:
    """I/O edge: read the stage outputs, write the claims table."""
    ng = open_dataset(inp["ngf"], stage="ngf") if "ngf" in inp else None
    rows = table(open_dataset(inp["beta"], stage="fit"),
                 open_dataset(inp["params"], stage="model"),
                 open_dataset(inp["predictions"], stage="model"),
                 [open_dataset(p, stage="profile") for p in inp["profiles"]],
                 [open_dataset(p, stage="fit") for p in inp["fits"]], ng)
    for out in outputs:
        write_csv(rows, out)
