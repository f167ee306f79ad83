"""Profile stage: continuum fields across the channel from a DEM run (sections III-IV).

Fields are averaged along the flow over the measured band (a top-hat in x) and
over the samples of each steady window, with a 1D kernel in y (Goldhirsch 2010):
    density   rho(y)      = (1/L) sum_i m_i phi(y - y_i)
    contact   sigma_ab(y) = (1/L) sum_c w_c f_a l_b int_0^1 phi(y - y_a + s l_y) ds
    kinetic   sigma_ab(y) = (1/L) sum_i m_i v'_a v'_b phi(y - y_i)
with f the force on grain a and l = r_a - r_b (grain pairs) or r_a - contact point
(walls, Weinhart et al. 2012), so the stress is compressive-positive and momentum
balance d tau/dy = rho g cos(theta) holds up to the walls.  Stresses are reported
in units of rho g d with rho the measured bulk density of the band.
The velocity profile u(y) is the experiment's: binned relative displacement of
grains over the plate displacement (section II).  Pure functions of run datasets; the
stage's reading and writing is chuteflow.stages.profile, the kernels chuteflow.core.kernels.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..core.io import var
from ..core.kernels import disk_strip_area, kernel_cdf, kernel_pdf, line_kernel
from ..core.scene import WINDOW_STRIDE
from ..engines import pymunk as dem
from . import alongflow


class ProfileError(RuntimeError):
    pass


# --- one run -------------------------------------------------------------------
def _window_of_samples(run: xr.Dataset) -> np.ndarray:
    travel = run["sample_travel"].values
    w_of_s = np.full(len(travel), -1, dtype=np.int64)
    for w, (a, b) in enumerate(zip(run["window_start"].values, run["window_end"].values)):
        w_of_s[(travel > a + 1e-9) & (travel <= b + 1e-9)] = w
    return w_of_s


# Fields of one window, one function each; all take the window's grain records `g` and
# contact records `c` (dicts of arrays, see _window_records) and the band geometry.
HIST_RANGE, HIST_BINS = 6.0, 60   # normalised deviations -6..6 in 0.2-wide bins


def velocity_bins(g: dict, band: dict) -> tuple[np.ndarray, np.ndarray]:
    """u(y) the experiment's way: relative displacement dx/dX binned at mid-step y."""
    edges = band["edges"]
    nb = len(edges) - 1
    y_mid = g["y"] - 0.5 * g["dy"]
    idx = np.clip(np.digitize(y_mid, edges) - 1, 0, nb - 1)
    cnt = np.bincount(idx, minlength=nb)
    sdx = np.bincount(idx, weights=g["dx"], minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(cnt > 0, sdx / np.maximum(cnt, 1) / band["ds_travel"], np.nan)
    return u, cnt


def band_flux(g: dict, band: dict) -> float:
    """Flux condition eq. 1: mass-weighted mean relative displacement in the band."""
    return float(np.sum(g["m"] * g["dx"]) / (np.sum(g["m"]) * band["ds_travel"]))


def kernel_fields(g: dict, band: dict, ns: int) -> dict:
    """Kernel density, concentration, velocity and kinetic stress (before the wall
    correction): rho, C_kernel, ucg, kxx, kyy, kxy on the grid y."""
    yg, L = band["yg"], band["L"]
    Kg = kernel_pdf(yg[:, None] - g["y"][None, :], band["kind"], band["kw"])
    m_r = g["m"]
    rho = Kg @ m_r / (L * ns)
    C_k = Kg @ (math.pi * g["r"] ** 2) / (L * ns)
    mom = Kg @ (m_r * g["vx"]) / (L * ns)
    ucg = np.where(rho > 1e-9, mom / np.maximum(rho, 1e-12), np.nan)
    # Kinetic stress from velocity fluctuations about the local mean.
    vpx = g["vx"] - np.interp(g["y"], yg, np.nan_to_num(ucg))
    vpy = g["vy"]
    return {"rho": rho, "C_kernel": C_k, "ucg": ucg,
            "kxx": Kg @ (m_r * vpx * vpx) / (L * ns), "kyy": Kg @ (m_r * vpy * vpy) / (L * ns),
            "kxy": Kg @ (m_r * vpx * vpy) / (L * ns)}


def box_concentration(g: dict, band: dict, ns: int) -> np.ndarray:
    """The experiment's concentration: area fraction in a sliding box box_width wide."""
    b, half, L = band["half_width"], band["box_half"], band["L"]
    return np.array([disk_strip_area(g["y"], g["r"], max(-b, yy - half), min(b, yy + half)).sum()
                     / ((min(b, yy + half) - max(-b, yy - half)) * L * ns)
                     for yy in band["yg"]])


def contact_weights(c: dict, band: dict) -> np.ndarray:
    """Fraction of a contact's two ends inside the band (a top-hat average along x); in a
    periodic cell (the band is the whole period) every contact counts once, whole."""
    if band.get("period"):
        return np.ones(len(c["ax"]))
    xa, xb = c["ax"], c["ax"] - c["lx"]
    in_a = ((c["px"] - xa) >= band["h_lo"]) & ((c["px"] - xa) <= band["h_hi"])
    in_b = ((c["px"] - xb) >= band["h_lo"]) & ((c["px"] - xb) <= band["h_hi"])
    return 0.5 * (in_a.astype(float) + in_b.astype(float))


def contact_stress(c: dict, band: dict, ns: int, wgt: np.ndarray) -> dict:
    """Contact stress, each contact spread along its branch vector: sxx, syy, sxy."""
    Kl = line_kernel(band["yg"], c["ay"], c["ly"], band["kind"], band["kw"])
    L = band["L"]
    return {"sxx": Kl @ (wgt * c["fx"] * c["lx"]) / (L * ns),
            "syy": Kl @ (wgt * c["fy"] * c["ly"]) / (L * ns),
            "sxy": Kl @ (wgt * 0.5 * (c["fx"] * c["ly"] + c["fy"] * c["lx"])) / (L * ns)}


def wall_friction(c: dict, wgt: np.ndarray) -> tuple[float, float]:
    """Effective wall friction |sum f_x| / |sum f_y| on each wall (paper: 18 deg)."""
    wall = c["partner"] == dem.WALL
    low, up = wall & (c["ay"] < 0), wall & (c["ay"] > 0)
    fx, fy = c["fx"], c["fy"]
    mu_lo = abs(np.sum((wgt * fx)[low])) / max(abs(np.sum((wgt * fy)[low])), 1e-12)
    mu_up = abs(np.sum((wgt * fx)[up])) / max(abs(np.sum((wgt * fy)[up])), 1e-12)
    return mu_lo, mu_up


def stress_fluctuations(c: dict, band: dict, s_in: np.ndarray, scales: list[float],
                        mu_yield: float = math.nan) -> dict:
    """Stress fluctuations at the scale of a few grains, one snapshot at a time: virial
    shear (and normal sigma_y) stress of the contacts whose midpoint lies in an l x l cell,
    per cell size l: std and mean over snapshots and cells along x, on the grid y, and the
    pdf of the normalised deviations.  In force/length units here; divided by the same
    bulk density as the mean stresses later, so std/mean ratios compare like with like.

    The std is split into a column-wide part (the cells' mean along x in one snapshot,
    varying between snapshots: stick-slip of the whole band) and a local part (a cell's
    deviation from that mean); independent local fluctuations fall as 1/l.  The yield
    fraction is the share of cells with |tau| >= mu_yield sigma_y (the picture behind
    eq. 4: material flows where the local stress reaches the yield stress)."""
    b, L, yg = band["half_width"], band["L"], band["yg"]
    ns = len(s_in)
    hist_edges = np.linspace(-HIST_RANGE, HIST_RANGE, HIST_BINS + 1)
    fxc, fyc, lxc, lyc = c["fx"], c["fy"], c["lx"], c["ly"]
    mx = c["ax"] - 0.5 * lxc
    my = c["ay"] - 0.5 * lyc
    out = {"fl_std": [], "fl_mean": [], "fl_sy_std": [], "fl_hist": [], "fl_col_std": [],
           "fl_loc_std": [], "yield_fraction": []}
    for ell in scales:
        ncy = max(1, int(math.floor(2 * b / ell)))
        ncx = max(1, int(math.floor(L / ell)))
        hh = c["px"] - mx - band["h_lo"]
        if band.get("period"):   # a contact's midpoint may lie across the period's edge
            hh = np.mod(hh, band["period"])
        iy = np.floor((my + b) / ell).astype(int)
        ix = np.floor(hh / ell).astype(int)
        ok = (iy >= 0) & (iy < ncy) & (ix >= 0) & (ix < ncx)
        s_local = np.searchsorted(s_in, c["sample"])
        cell = (s_local * ncx + ix) * ncy + iy
        ncell = ns * ncx * ncy
        tau_c = np.bincount(cell[ok], weights=(0.5 * (fxc * lyc + fyc * lxc))[ok],
                            minlength=ncell) / (ell * ell)
        sy_c = np.bincount(cell[ok], weights=(fyc * lyc)[ok], minlength=ncell) / (ell * ell)
        tau_c = tau_c.reshape(ns * ncx, ncy)
        sy_c = sy_c.reshape(ns * ncx, ncy)
        ycell = -b + ell * (np.arange(ncy) + 0.5)
        # Interpolate column statistics onto the common grid for storage.
        out["fl_std"].append(np.interp(yg, ycell, tau_c.std(axis=0)))
        out["fl_mean"].append(np.interp(yg, ycell, tau_c.mean(axis=0)))
        out["fl_sy_std"].append(np.interp(yg, ycell, sy_c.std(axis=0)))
        dev = (tau_c - tau_c.mean(axis=0)) / max(float(np.mean(tau_c.std(axis=0))), 1e-12)
        out["fl_hist"].append(np.histogram(dev.ravel(), bins=hist_edges, density=True)[0])
        per_snap = tau_c.reshape(ns, ncx, ncy)
        row_mean = per_snap.mean(axis=1)                      # (ns, ncy): the band's stress
        out["fl_col_std"].append(np.interp(yg, ycell, row_mean.std(axis=0)))
        local = (per_snap - row_mean[:, None, :]).reshape(ns * ncx, ncy)
        out["fl_loc_std"].append(np.interp(yg, ycell, local.std(axis=0)))
        with np.errstate(invalid="ignore"):
            at_yield = np.abs(tau_c) >= mu_yield * sy_c
        out["yield_fraction"].append(np.interp(yg, ycell, at_yield.mean(axis=0)))
    return out


def _band_geometry(run: xr.Dataset, p: dict) -> dict:
    b = float(run.attrs["half_width"])
    nb = int(round(2 * b / p["bin_width"]))
    edges = np.linspace(-b, b, nb + 1)
    return {"half_width": b, "tilt": float(run.attrs["tilt_deg"]),
            "L": float(run.attrs["band_h_hi"] - run.attrs["band_h_lo"]),
            "h_lo": float(run.attrs["band_h_lo"]), "h_hi": float(run.attrs["band_h_hi"]),
            "ds_travel": float(run.attrs["sample_interval_travel"]),
            "edges": edges, "yc": 0.5 * (edges[1:] + edges[:-1]),
            "yg": np.linspace(-b, b, int(round(2 * b / p["grid_spacing"])) + 1),
            "kind": p["kernel"], "kw": float(p["kernel_width"]),
            "box_half": 0.5 * p["box_width"],
            "period": float(run.attrs.get("periodic_length", 0.0))}


def _run_records(run: xr.Dataset) -> tuple[dict, dict]:
    """The run's grain and contact records as float arrays (plate position per contact)."""
    g = {"sample": run["record_sample"].values}
    for key in ("x", "y", "dx", "dy", "vx", "vy"):
        g[key] = run[key].values.astype(float)
    grain = run["record_grain"].values
    g["m"], g["r"] = run["mass"].values[grain], run["radius"].values[grain]
    c = {"sample": run["contact_sample"].values, "partner": run["contact_b"].values}
    for key in ("fx", "fy", "ax", "ay", "lx", "ly"):
        c[key] = run[key].values.astype(float)
    c["px"] = run["plate_x"].values[c["sample"]]
    return g, c


def _select(records: dict, samples: np.ndarray) -> dict:
    mask = np.isin(records["sample"], samples)
    return {k: v[mask] for k, v in records.items()}


def _steady_windows(run: xr.Dataset, p: dict, scene_id: str) -> np.ndarray:
    if not run.attrs.get("steady", 0) and not p["allow_unsteady"]:
        raise ProfileError(
            f"{scene_id}: the run never reached steady state (flux condition eq. 1 and "
            "window-to-window agreement); refusing to report a profile. Lengthen "
            "simulate.max_travel or set profile.allow_unsteady to inspect it anyway.")
    windows = np.nonzero(run["window_steady"].values == 1)[0]
    if p["allow_unsteady"] and len(windows) == 0:
        windows = np.arange(run.sizes["window"])
    if len(windows) == 0:
        raise ProfileError(f"{scene_id}: no steady window to coarse-grain")
    return windows


def coarse_grain_run(run: xr.Dataset, p: dict) -> xr.Dataset:
    """Per-window profiles of one run (windows in steady state only)."""
    scene_id = run.attrs["title"].split()[-1]
    windows = _steady_windows(run, p, scene_id)
    band = _band_geometry(run, p)
    grains, contacts = _run_records(run)
    w_of_s = _window_of_samples(run)
    scales = [float(s) for s in p["fluct_cells"]]
    out = {k: [] for k in ("u", "u_n", "flux", "rho", "C", "C_kernel", "ucg", "sxx", "syy",
                           "sxy", "kxx", "kyy", "kxy", "mu_lower", "mu_upper",
                           "fl_std", "fl_mean", "fl_sy_std", "fl_hist", "fl_col_std",
                           "fl_loc_std", "yield_fraction")}
    used = []
    for w in windows:
        s_in = np.nonzero(w_of_s == w)[0]
        ns = len(s_in)
        if ns == 0:
            continue
        used.append(w)
        g, c = _select(grains, s_in), _select(contacts, s_in)
        u, cnt = velocity_bins(g, band)
        wgt = contact_weights(c, band)
        mu = wall_friction(c, wgt)
        fields = {"u": u, "u_n": cnt, "flux": band_flux(g, band), "C": box_concentration(g, band, ns),
                  **kernel_fields(g, band, ns), **contact_stress(c, band, ns, wgt),
                  **dict(zip(("mu_lower", "mu_upper"), mu)),
                  # yield at the window's own effective wall friction (model phi: measured)
                  **stress_fluctuations(c, band, s_in, scales, 0.5 * (mu[0] + mu[1]))}
        for key, values in out.items():
            values.append(fields[key])
    A = {k: np.array(v) for k, v in out.items()}
    column = alongflow.window_fields(run, np.array(used)) if alongflow.has_column(run) else None
    ds = _profile_dataset(A, band, np.array(used), scales,
                          float(run.attrs.get("gravity_scale", 1.0)), column)
    ds.attrs.update(band_h_lo=band["h_lo"], band_h_hi=band["h_hi"],
                    column_height=float(run.attrs.get("column_height", math.nan)))
    return ds


# Kernel fields that lose mass beyond the walls (Shepard-corrected), and the fluctuation
# statistics that are stresses (in rho_bulk g d like the mean stresses).
KERNEL_FIELDS = ("rho", "C_kernel", "sxx", "syy", "sxy", "kxx", "kyy", "kxy")
FLUCTUATION_STRESSES = ("fl_std", "fl_mean", "fl_sy_std", "fl_col_std", "fl_loc_std")


def shepard_corrected(A: dict, band: dict) -> dict:
    """Kernel mass falling outside [-b, b] is lost next to the walls; renormalise the
    kernel fields by the kernel's integral over the section (Shepard correction)."""
    b, yg, kind, kw = band["half_width"], band["yg"], band["kind"], band["kw"]
    inside = kernel_cdf(b - yg, kind, kw) - kernel_cdf(-b - yg, kind, kw)
    return {**A, **{key: A[key] / inside for key in KERNEL_FIELDS}}


def bulk_density(rho: np.ndarray, band: dict) -> float:
    """rho_bulk: the band's mean density more than a grain from the walls."""
    return float(np.mean(rho[:, np.abs(band["yg"]) <= band["half_width"] - 1]))


def stored_fields(A: dict, rho_bulk: float, unit: float) -> dict:
    """The per-window fields as stored: density over rho_bulk, stresses (contact plus
    kinetic) and their fluctuations in units of `unit` = rho_bulk g d."""
    F = dict(A, rho=A["rho"] / rho_bulk, sigma_x=(A["sxx"] + A["kxx"]) / unit,
             sigma_y=(A["syy"] + A["kyy"]) / unit, tau=(A["sxy"] + A["kxy"]) / unit,
             tau_kinetic=A["kxy"] / unit)
    F.update({key: A[key] / unit for key in FLUCTUATION_STRESSES})
    return F


# The per-window variables of a profile: (name, field of stored_fields, dims, units,
# long_name); dims W = (window, y_bin), G = (window, y), S = (window, cell_size, y).
_W, _G, _S, _ONE = ("window", "y_bin"), ("window", "y"), ("window", "cell_size", "y"), ("window",)
WINDOW_VARIABLES = (
    ("u_window", "u", _W, "1", "relative displacement dx/dX per window (velocity / plate speed)"),
    ("count_window", "u_n", _W, "1", "grain records per bin"),
    ("flux_window", "flux", _ONE, "1", "flux condition eq. 1: mass-weighted mean u in the band"),
    ("rho_window", "rho", _G, "1", "density over the band's bulk density"),
    ("C_window", "C", _G, "1", "concentration (area fraction) in a sliding box, experiment's way"),
    ("C_kernel_window", "C_kernel", _G, "1", "concentration (area fraction), kernel coarse-grained"),
    ("ucg_window", "ucg", _G, "1", "kernel coarse-grained velocity over plate speed"),
    ("sigma_x_window", "sigma_x", _G, "rho g d", "normal stress along the channel"),
    ("sigma_y_window", "sigma_y", _G, "rho g d", "normal stress across the channel"),
    ("tau_window", "tau", _G, "rho g d", "shear stress sigma_xy"),
    ("tau_kinetic_window", "tau_kinetic", _G, "rho g d", "kinetic part of the shear stress"),
    ("wall_mu_lower_window", "mu_lower", _ONE, "1",
     "effective friction |F_x|/|F_y| on the wall at y = -b"),
    ("wall_mu_upper_window", "mu_upper", _ONE, "1",
     "effective friction |F_x|/|F_y| on the wall at y = +b"),
    ("tau_fluct_std_window", "fl_std", _S, "rho g d",
     "standard deviation of the cell shear stress (snapshots, cells of cell_size)"),
    ("tau_cell_mean_window", "fl_mean", _S, "rho g d", "mean cell shear stress"),
    ("sigma_y_fluct_std_window", "fl_sy_std", _S, "rho g d",
     "standard deviation of the cell normal stress sigma_y"),
    ("tau_fluct_hist_window", "fl_hist", ("window", "cell_size", "dev_bin"), "1",
     "pdf of (tau_cell - mean)/std"),
    ("tau_fluct_column_std_window", "fl_col_std", _S, "rho g d",
     "column-wide part of the cell shear stress std (band mean along x per snapshot)"),
    ("tau_fluct_local_std_window", "fl_loc_std", _S, "rho g d",
     "local part of the cell shear stress std (deviation from the band mean)"),
    ("yield_fraction_window", "yield_fraction", _S, "1",
     ("fraction of cells with |tau| >= mu_wall sigma_y (at yield; mu_wall the measured "
      "wall friction)")),
)


def _profile_dataset(A: dict, band: dict, windows, scales, g_scale: float,
                     column=None) -> xr.Dataset:
    """Wall (Shepard) correction, units of rho_bulk g d, and the per-window dataset."""
    A = shepard_corrected(A, band)
    rho_bulk = bulk_density(A["rho"], band)
    unit = rho_bulk * g_scale  # stresses in rho_bulk g d (d = 1; g = 1 unless scaled)
    F = stored_fields(A, rho_bulk, unit)
    hist_edges = np.linspace(-HIST_RANGE, HIST_RANGE, HIST_BINS + 1)
    nw = A["u"].shape[0]
    ds = xr.Dataset(
        {name: var(F[key], dims, units, long_name)
         for name, key, dims, units, long_name in WINDOW_VARIABLES},
        coords={
            "window": var(windows[:nw], ("window",), "1", "index of the run's steady window"),
            "y_bin": var(band["yc"], ("y_bin",), "d",
                         "centre of the velocity bin across the channel", bounds="y_bin_bounds"),
            "y": var(band["yg"], ("y",), "d", "position across the channel"),
            "cell_size": var(np.array(scales), ("cell_size",), "d",
                             "edge of the square cells for stress fluctuations"),
            "dev_bin": var(0.5 * (hist_edges[1:] + hist_edges[:-1]), ("dev_bin",), "1",
                           "normalised shear-stress deviation", bounds="dev_bin_bounds"),
        },
        attrs={"rho_bulk_sim": rho_bulk, "half_width": band["half_width"],
               "tilt_deg": band["tilt"]},
    )
    if column is not None:  # the column along x and the band's budget (chuteflow.profile.alongflow)
        data, coords = alongflow.to_variables(*column[:1], unit, *column[1:])
        ds = ds.assign_coords(coords).assign(data)
    return ds


# --- combining seeds and summarising --------------------------------------------
def _mean_se(da: xr.DataArray, seeds: np.ndarray):
    """Mean over windows; standard error from seed means when there are >= 2 seeds
    (windows of one run are correlated), else from windows."""
    mean = da.mean("window")
    useeds = np.unique(seeds)
    if len(useeds) >= 2:
        per = da.groupby(xr.DataArray(seeds, dims="window", name="seed")).mean("window")
        se = per.std("seed", ddof=1) / math.sqrt(len(useeds))
    else:
        n = da.count("window")
        se = da.std("window", ddof=1) / np.sqrt(np.maximum(n, 1))
    return mean, se

PRECISION_ATTRS = ("precision_target_beta_se", "precision_target_u_se", "precision_beta_se",
                   "precision_u_se", "precision_met", "precision_capped")
RUN_VARS = ("record_sample", "x", "y", "dx", "contact_sample", "fx", "fy", "lx", "ly",
            "window_steady", "sample_travel")


# Per-window variable -> the name of its mean over windows (with a `_se` beside it).
MEAN_FIELDS = {"u": "u_window", "C": "C_window", "C_kernel": "C_kernel_window",
               "rho": "rho_window", "ucg": "ucg_window", "sigma_x": "sigma_x_window",
               "sigma_y": "sigma_y_window", "tau": "tau_window",
               "tau_fluct_std": "tau_fluct_std_window", "sigma_y_fluct_std":
               "sigma_y_fluct_std_window", "tau_fluct_hist": "tau_fluct_hist_window",
               "wall_mu_lower": "wall_mu_lower_window", "wall_mu_upper": "wall_mu_upper_window",
               "flux": "flux_window", "tau_fluct_column_std": "tau_fluct_column_std_window",
               "tau_fluct_local_std": "tau_fluct_local_std_window",
               "yield_fraction": "yield_fraction_window"}


def concat_windows(per_run: list[xr.Dataset], seeds: list[int]) -> tuple[xr.Dataset, np.ndarray]:
    """The windows of every seed's run in one dataset (numbered WINDOW_STRIDE x run +
    window) and the seed of each window."""
    ds = xr.concat([d.assign_coords(window=np.arange(d.sizes["window"]) + WINDOW_STRIDE * i)
                    for i, d in enumerate(per_run)], dim="window", combine_attrs="override",
                   join="outer")  # column fields: runs of one scene differ in height
    seed_w = np.concatenate([[s] * d.sizes["window"] for s, d in zip(seeds, per_run)])
    ds["seed"] = var(seed_w, ("window",), "1", "seed of the run the window comes from")
    ds["window"].attrs.update(units="1", long_name=f"window ({WINDOW_STRIDE} x run + index)")
    return ds, seed_w


def add_means(ds: xr.Dataset, seed_w: np.ndarray) -> None:
    """Mean over windows and its standard error (_mean_se) of every per-window field."""
    names = dict(MEAN_FIELDS)
    names.update({k: k + "_window" for k in alongflow.VARIABLES if k + "_window" in ds})
    for short, full in names.items():
        m, se = _mean_se(ds[full], seed_w)
        attrs = dict(ds[full].attrs)
        ds[short] = (m.dims, m.values, {**attrs, "long_name": attrs["long_name"] + " (mean)"})
        ds[short + "_se"] = (se.dims, se.values,
                             {**attrs, "long_name": "standard error of " + attrs["long_name"]})


def momentum_balance(ds: xr.Dataset, seed_w: np.ndarray, core: np.ndarray, tilt: float):
    """d tau/dy away from the walls against cos theta (eq. 2/7): the slope of the mean
    tau, its relative error, and the signed balance (d tau/dy)/cos theta - 1 per window
    (its error from seeds, or windows, like every other profile quantity): mean, se."""
    yg = ds["y"].values
    slope = float(np.polyfit(yg[core], ds["tau"].values[core], 1)[0]) if core.sum() > 2 else math.nan
    expected = math.cos(math.radians(tilt))
    slopes_w = (np.array([np.polyfit(yg[core], t[core], 1)[0] for t in ds["tau_window"].values])
                if core.sum() > 2 else np.full(ds.sizes["window"], math.nan))
    mb_mean, mb_se = _mean_se(xr.DataArray(slopes_w / expected - 1.0, dims="window"), seed_w)
    return slope, abs(slope - expected) / expected, float(mb_mean), float(mb_se)


def add_checks(ds: xr.Dataset, seed_w: np.ndarray, b: float, tilt: float, p: dict) -> bool:
    """The checks written into the dataset (the paper's eq. 1, eq. 2/7, eq. 3), the
    wall friction angle and int u dy / 2b; returns whether the flux condition holds."""
    flux_ok = abs(float(ds["flux"]) - 1.0) <= p["flux_tol"]
    core = np.abs(ds["y"].values) <= b - p["wall_exclusion"]
    slope, mom_err, mb_mean, mb_se = momentum_balance(ds, seed_w, core, tilt)
    sy = ds["sigma_y"].values[core]
    sy_spread = float((sy.max() - sy.min()) / sy.mean()) if core.any() else math.nan
    ds["flux_check"] = ((), int(flux_ok), {"units": "flag", "long_name":
                        f"1 if |mean flux - 1| <= {p['flux_tol']} (eq. 1), else unsteady"})
    ds["tau_slope"] = ((), slope, {"units": "1", "long_name":
                       "d tau/dy away from the walls (expected cos theta, eq. 2/7)"})
    ds["momentum_balance_error"] = ((), mom_err, {"units": "1", "long_name":
                                    "relative error of d tau/dy against cos theta"})
    ds["momentum_balance"] = ((), mb_mean, {"units": "1", "long_name":
                              "signed momentum balance (d tau/dy)/cos theta - 1, mean of windows"})
    ds["momentum_balance_se"] = ((), mb_se, {"units": "1", "long_name":
                                 "standard error of momentum_balance (seeds, else windows)"})
    ds["sigma_y_spread"] = ((), sy_spread, {"units": "1", "long_name":
                            "(max - min)/mean of sigma_y away from the walls (eq. 3: 0)"})
    mu_eff = 0.5 * (float(ds["wall_mu_lower"]) + float(ds["wall_mu_upper"]))
    ds["wall_friction_angle_deg"] = ((), math.degrees(math.atan(mu_eff)), {
        "units": "degree", "long_name": "effective wall friction angle atan(|tau|/sigma_y) "
        "from wall contact forces, mean of both walls"})
    ds["integral_u"] = ((), float(np.nansum(ds["u"].values) * p["bin_width"] / (2 * b)),
                        {"units": "1", "long_name": "int u dy / 2b from the binned profile"})
    return flux_ok


def scene_attrs(ds: xr.Dataset, per_run: list[xr.Dataset], seeds: list[int], run_attrs: list[dict], p: dict,
                flux_ok: bool) -> dict:
    """Global attributes of a scene's profile: geometry, seeds, steadiness, the runs'
    means and, with a precision target (simulate.precision), what each seed reached."""
    b, tilt = float(per_run[0].attrs["half_width"]), float(per_run[0].attrs["tilt_deg"])
    attrs = {
        "title": f"chuteflow profiles, 2b = {2 * b:g}, tilt {tilt:g} deg",
        "half_width": b, "width": 2 * b, "tilt_deg": tilt, "seeds": ",".join(map(str, seeds)),
        "steady": int(flux_ok), "n_windows": int(ds.sizes["window"]),
        "wall_exclusion": float(p["wall_exclusion"]),
        "variant": run_attrs[0]["variant"], "column": run_attrs[0]["column"],
        "inertial_number": float(np.nanmean([a["inertial_number"] for a in run_attrs])),
        "rho_bulk_sim": float(np.mean([d.attrs["rho_bulk_sim"] for d in per_run])),
        **{k: float(np.mean([d.attrs[k] for d in per_run]))
           for k in ("band_h_lo", "band_h_hi", "column_height")},
    }
    if all("precision_met" in a for a in run_attrs):
        for key in PRECISION_ATTRS:
            attrs[key] = ",".join(f"{float(a[key]):.4g}" for a in run_attrs)
        attrs["precision_met_all"] = int(all(int(a["precision_met"]) for a in run_attrs))
    return attrs


def combine(per_run: list[xr.Dataset], seeds: list[int], run_attrs: list[dict], p: dict):
    """Concatenate the windows of every seed of a scene and add means, errors, checks."""
    ds, seed_w = concat_windows(per_run, seeds)
    add_means(ds, seed_w)
    b, tilt = float(per_run[0].attrs["half_width"]), float(per_run[0].attrs["tilt_deg"])
    flux_ok = add_checks(ds, seed_w, b, tilt, p)
    ds.attrs.update(scene_attrs(ds, per_run, seeds, run_attrs, p, flux_ok))
    return ds


def excluded_because(run: xr.Dataset, p: dict) -> str | None:
    """Why a run is left out of its scene's profile ("jammed", "never steady"), or None:
    unsteady runs are excluded unless profile.allow_unsteady."""
    if run.attrs.get("steady", 0) or p["allow_unsteady"]:
        return None
    return "jammed" if run.attrs.get("jammed", 0) else "never steady"
