"""Profiles along the flow: the column from plate to lid, and the band's force budget.

The simulate stage records, per window, coarse sums on (h, y) cells (h = height above the
plate) and the band's momentum budget along x (chuteflow.simulate.column).  Here they become fields
per window in the units of the other profiles: sigma_x, sigma_y, tau and the concentration
along h, across the channel's core (|y| <= b/2) and its outer parts, the along-flow
velocity u(h), the fraction of a slice's weight the walls carry (1 in a saturated,
uniform Janssen column), and the budget's terms over the band's weight (weight + wall +
upper cut + lower cut + plate/lid = inertia; closure = their sum minus inertia).

A uniform band has sigma_x flat along h and walls carrying its weight: the budget then
reads wall = -1 and the two cuts equal and opposite.  A deficit of the momentum balance
d tau/dy against the weight (eq. 2) is carried by the cuts: sigma_x growing towards the
plate (lower cut pushing harder than the upper).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..core.io import var

BUDGET_TERMS = ("weight", "wall", "upper", "lower", "other", "inertia")


def has_column(run: xr.Dataset) -> bool:
    """Runs made before the column fields were recorded lack them."""
    return "column_sxx_sum" in run


def window_fields(run: xr.Dataset, windows) -> dict:
    """Per steady window: column fields along h (sim units: grain density 1) and budget
    terms.  Arrays have the windows first."""
    b = float(run.attrs["half_width"])
    dh = float(run.attrs["column_slice"])
    y_cell = run["y_cell"].values
    dy = 2 * b / len(y_cell)
    core = np.abs(y_cell) <= 0.5 * b
    sel = {k: run[k].values[windows] for k in (
        "column_sxx_sum", "column_syy_sum", "column_sxy_sum", "column_area", "column_mass",
        "column_mdx", "column_wall_fx")}
    tilt = np.radians(float(run.attrs["tilt_deg"]))
    gx = float(run.attrs.get("gravity_scale", 1.0)) * np.cos(tilt)
    out = {}
    for name, key in (("sigma_x", "column_sxx_sum"), ("sigma_y", "column_syy_sum"),
                      ("tau", "column_sxy_sum")):
        s = sel[key]
        out[f"col_{name}"] = s.sum(axis=2) / (2 * b * dh)
        out[f"col_{name}_core"] = s[:, :, core].sum(axis=2) / (core.sum() * dy * dh)
        out[f"col_{name}_outer"] = s[:, :, ~core].sum(axis=2) / max((~core).sum() * dy * dh, 1e-12)
    out["col_sigma_x_hy"] = sel["column_sxx_sum"] / (dy * dh)
    out["col_C"] = sel["column_area"].sum(axis=2) / (2 * b * dh)
    mass = sel["column_mass"].sum(axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        out["col_u"] = np.where(mass > 0, sel["column_mdx"].sum(axis=2) / np.maximum(mass, 1e-12)
                                / float(run.attrs["sample_interval_travel"]), np.nan)
        out["col_wall_carried"] = np.where(mass > 0, -sel["column_wall_fx"]
                                           / np.maximum(gx * mass, 1e-12), np.nan)
    # slices past the column's top hold no grains
    empty = mass <= 0
    for key in ("col_sigma_x", "col_sigma_y", "col_tau", "col_sigma_x_core",
                "col_sigma_y_core", "col_tau_core", "col_sigma_x_outer", "col_sigma_y_outer",
                "col_tau_outer", "col_C"):
        out[key] = np.where(empty, np.nan, out[key])
    out["col_sigma_x_hy"] = np.where(empty[:, :, None], np.nan, out["col_sigma_x_hy"])
    weight = run["budget_weight"].values[windows]
    for term in BUDGET_TERMS:
        out[f"budget_{term}"] = run[f"budget_{term}"].values[windows] / weight
    out["budget_closure"] = (sum(out[f"budget_{t}"] for t in BUDGET_TERMS if t != "inertia")
                             - out["budget_inertia"])
    # the cuts' forces as along-flow stresses, per cell across the channel and in all
    out["cut_sigma_x_upper_y"] = run["budget_upper_y"].values[windows] / dy
    out["cut_sigma_x_lower_y"] = -run["budget_lower_y"].values[windows] / dy
    out["cut_sigma_x_upper"] = run["budget_upper"].values[windows] / (2 * b)
    out["cut_sigma_x_lower"] = -run["budget_lower"].values[windows] / (2 * b)
    out["lid_sigma_x"] = np.full(len(windows), float(run.attrs["lid_force"]) / (2 * b))
    return out, run["h_slice"].values, y_cell


STRESS_KEYS = ("col_sigma_x", "col_sigma_y", "col_tau", "col_sigma_x_core", "col_sigma_y_core",
               "col_tau_core", "col_sigma_x_outer", "col_sigma_y_outer", "col_tau_outer",
               "col_sigma_x_hy", "cut_sigma_x_upper_y", "cut_sigma_x_lower_y",
               "cut_sigma_x_upper", "cut_sigma_x_lower", "lid_sigma_x")

# (name, dims after window, units, long_name)
VARIABLES = {
    "col_sigma_x": (("h",), "rho g d", "sigma_xx along the column (contact virial, full width)"),
    "col_sigma_y": (("h",), "rho g d", "sigma_yy along the column (full width)"),
    "col_tau": (("h",), "rho g d", "sigma_xy along the column (full width)"),
    "col_sigma_x_core": (("h",), "rho g d", "sigma_xx along the column, core |y| <= b/2"),
    "col_sigma_y_core": (("h",), "rho g d", "sigma_yy along the column, core |y| <= b/2"),
    "col_tau_core": (("h",), "rho g d", "sigma_xy along the column, core |y| <= b/2"),
    "col_sigma_x_outer": (("h",), "rho g d", "sigma_xx along the column, |y| > b/2"),
    "col_sigma_y_outer": (("h",), "rho g d", "sigma_yy along the column, |y| > b/2"),
    "col_tau_outer": (("h",), "rho g d", "sigma_xy along the column, |y| > b/2"),
    "col_sigma_x_hy": (("h", "y_cell"), "rho g d", "sigma_xx on the (h, y) cells"),
    "col_C": (("h",), "1", "concentration (area fraction by grain centres) along the column"),
    "col_u": (("h",), "1", "mean relative displacement dx/dX along the column"),
    "col_wall_carried": (("h",), "1",
                         "fraction of the slice's weight carried by the walls (1: saturated)"),
    **{f"budget_{t}": ((), "1", f"band force budget: {t} over the band's weight")
       for t in BUDGET_TERMS},
    "budget_closure": ((), "1", ("band force budget: weight + wall + cuts + plate/lid - "
                                 "inertia, over the weight (Newton: 0)")),
    "cut_sigma_x_upper_y": (("y_cell",), "rho g d",
                            "sigma_xx across the band's upper cut (lid side), from its contacts"),
    "cut_sigma_x_lower_y": (("y_cell",), "rho g d",
                            "sigma_xx across the band's lower cut (plate side), from its contacts"),
    "cut_sigma_x_upper": ((), "rho g d", "mean sigma_xx across the band's upper cut"),
    "cut_sigma_x_lower": ((), "rho g d", "mean sigma_xx across the band's lower cut"),
    "lid_sigma_x": ((), "rho g d", "the lid's load over the gap 2b (0: free surface)"),
}


def to_variables(A: dict, unit: float, h, y_cell) -> tuple[dict, dict]:
    """Dataset variables (per window) and coordinates; stresses in rho_bulk g d."""
    data = {}
    for key, (dims, units, long_name) in VARIABLES.items():
        vals = np.asarray(A[key], float) / (unit if key in STRESS_KEYS else 1.0)
        data[key + "_window"] = var(vals, ("window", *dims), units, long_name)
    coords = {"h": var(np.asarray(h, float), ("h",), "d", "height above the plate (slice centre)"),
              "y_cell": var(np.asarray(y_cell, float), ("y_cell",), "d",
                            "position across the channel (cell centre of the column fields)")}
    return data, coords
