"""Profile stage: continuum fields across the channel from a DEM run (sections III-IV).

Fields are averaged along the flow over the measured band (a top-hat in x) and
over the samples of each steady window, with a 1D kernel in y (Goldhirsch 2010):
    density   rho(y)      = (1/L) sum_i m_i phi(y - y_i)
    contact   sigma_ab(y) = (1/L) sum_c w_c f_a l_b int_0^1 phi(y - y_a + s l_y) ds
    kinetic   sigma_ab(y) = (1/L) sum_i m_i v'_a v'_b phi(y - y_i)
with f the force on grain a and l = r_a - r_b (grain pairs) or r_a - contact point
(walls, Weinhart et al. 2012), so the stress is compressive-positive and momentum
balance d tau/dy = rho g cos(theta) holds up to the walls.  Stresses are reported
in units of rho g d with rho the measured bulk density of the band (DESIGN 1).
The velocity profile u(y) is the experiment's: binned relative displacement of
grains over the plate displacement (section II).
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np
import xarray as xr
from scipy import special

from . import dem
from .io import open_dataset, provenance, var, write_dataset


class ProfileError(RuntimeError):
    pass


# --- kernels -------------------------------------------------------------------
def kernel_pdf(s, kind: str, width: float):
    s = np.asarray(s, float)
    if kind == "gaussian":
        return np.exp(-0.5 * (s / width) ** 2) / (math.sqrt(2 * math.pi) * width)
    if kind == "lucy":
        x = np.minimum(np.abs(s) / width, 1.0)
        return 1.25 / width * (1 + 3 * x) * (1 - x) ** 3
    raise ValueError(f"profile.kernel must be 'gaussian' or 'lucy', got {kind!r}")


def kernel_cdf(s, kind: str, width: float):
    s = np.asarray(s, float)
    if kind == "gaussian":
        return 0.5 * (1.0 + special.erf(s / (math.sqrt(2) * width)))
    if kind == "lucy":
        x = np.minimum(np.abs(s) / width, 1.0)
        F = x - 2 * x ** 3 + 2 * x ** 4 - 0.6 * x ** 5
        return 0.5 + np.sign(s) * 1.25 * F
    raise ValueError(f"profile.kernel must be 'gaussian' or 'lucy', got {kind!r}")


def line_kernel(yg, y_a, l_y, kind, width):
    """int_0^1 phi(y - y_a + s l_y) ds for every grid point (rows) and segment (columns)."""
    d0 = yg[:, None] - y_a[None, :]
    ly = l_y[None, :]
    small = np.abs(ly) < 1e-6
    safe = np.where(small, 1.0, ly)
    integ = (kernel_cdf(d0 + ly, kind, width) - kernel_cdf(d0, kind, width)) / safe
    return np.where(small, kernel_pdf(d0 + 0.5 * ly, kind, width), integ)


def disk_strip_area(yc, r, y1, y2):
    """Area of disks (centres yc, radii r) between the lines y = y1 and y = y2 (y1 < y2)."""
    def below(t):  # area of a disk below the line y = yc + t
        t = np.clip(t, -r, r)
        return r * r * (np.arcsin(t / r) + math.pi / 2) + t * np.sqrt(np.maximum(r * r - t * t, 0))
    return below(y2 - yc) - below(y1 - yc)


# --- one run -------------------------------------------------------------------
def _window_of_samples(run: xr.Dataset) -> np.ndarray:
    travel = run["sample_travel"].values
    w_of_s = np.full(len(travel), -1, dtype=np.int64)
    for w, (a, b) in enumerate(zip(run["window_start"].values, run["window_end"].values)):
        w_of_s[(travel > a + 1e-9) & (travel <= b + 1e-9)] = w
    return w_of_s


def coarse_grain_run(run: xr.Dataset, p: dict) -> xr.Dataset:
    """Per-window profiles of one run (windows in steady state only)."""
    scene_id = run.attrs["title"].split()[-1]
    if not run.attrs.get("steady", 0) and not p["allow_unsteady"]:
        raise ProfileError(
            f"{scene_id}: the run never reached steady state (flux condition eq. 1 and "
            "window-to-window agreement); refusing to report a profile. Lengthen "
            "simulate.max_travel or set profile.allow_unsteady to inspect it anyway.")
    b = float(run.attrs["half_width"])
    tilt = float(run.attrs["tilt_deg"])
    kind, kw = p["kernel"], float(p["kernel_width"])
    L = float(run.attrs["band_h_hi"] - run.attrs["band_h_lo"])
    h_lo, h_hi = float(run.attrs["band_h_lo"]), float(run.attrs["band_h_hi"])
    ds_travel = float(run.attrs["sample_interval_travel"])
    nb = int(round(2 * b / p["bin_width"]))
    edges = np.linspace(-b, b, nb + 1)
    yc = 0.5 * (edges[1:] + edges[:-1])
    yg = np.linspace(-b, b, int(round(2 * b / p["grid_spacing"])) + 1)
    box_half = 0.5 * p["box_width"]

    w_of_s = _window_of_samples(run)
    windows = np.nonzero(run["window_steady"].values == 1)[0]
    if p["allow_unsteady"] and len(windows) == 0:
        windows = np.arange(run.sizes["window"])
    if len(windows) == 0:
        raise ProfileError(f"{scene_id}: no steady window to coarse-grain")
    rs = run["record_sample"].values
    cs = run["contact_sample"].values
    r_grain = run["record_grain"].values
    radius = run["radius"].values
    mass = run["mass"].values
    plate_x = run["plate_x"].values
    y = run["y"].values.astype(float)
    dxr, dyr = run["dx"].values.astype(float), run["dy"].values.astype(float)
    vx, vy = run["vx"].values.astype(float), run["vy"].values.astype(float)
    cb = run["contact_b"].values
    fx, fy = run["fx"].values.astype(float), run["fy"].values.astype(float)
    ax, ay = run["ax"].values.astype(float), run["ay"].values.astype(float)
    lx, ly = run["lx"].values.astype(float), run["ly"].values.astype(float)
    scales = [float(s) for s in p["fluct_cells"]]

    out = {k: [] for k in ("u", "u_n", "rho", "C", "C_kernel", "ucg", "sxx", "syy", "sxy",
                           "kxx", "kyy", "kxy", "flux", "mu_lower", "mu_upper",
                           "fl_std", "fl_mean", "fl_sy_std", "fl_hist")}
    hist_edges = np.linspace(-6, 6, 61)
    for w in windows:
        s_in = np.nonzero(w_of_s == w)[0]
        ns = len(s_in)
        if ns == 0:
            continue
        rmask = np.isin(rs, s_in)
        cmask = np.isin(cs, s_in)
        # Velocity profile, experiment's way: relative displacement dx/dX binned at mid-step y.
        y_mid = y[rmask] - 0.5 * dyr[rmask]
        idx = np.clip(np.digitize(y_mid, edges) - 1, 0, nb - 1)
        cnt = np.bincount(idx, minlength=nb)
        sdx = np.bincount(idx, weights=dxr[rmask], minlength=nb)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.where(cnt > 0, sdx / np.maximum(cnt, 1) / ds_travel, np.nan)
        m_r = mass[r_grain[rmask]]
        flux = float(np.sum(m_r * dxr[rmask]) / (np.sum(m_r) * ds_travel))
        # Kernel density, concentration and momentum.
        Kg = kernel_pdf(yg[:, None] - y[rmask][None, :], kind, kw)
        rho = Kg @ m_r / (L * ns)
        C_k = Kg @ (math.pi * radius[r_grain[rmask]] ** 2) / (L * ns)
        mom = Kg @ (m_r * vx[rmask]) / (L * ns)
        ucg = np.where(rho > 1e-9, mom / np.maximum(rho, 1e-12), np.nan)
        # Experiment's concentration: area fraction in a sliding box 1.5 d wide.
        rr = radius[r_grain[rmask]]
        C_box = np.array([disk_strip_area(y[rmask], rr, max(-b, yy - box_half),
                                          min(b, yy + box_half)).sum()
                          / ((min(b, yy + box_half) - max(-b, yy - box_half)) * L * ns)
                          for yy in yg])
        # Kinetic stress from velocity fluctuations about the local mean.
        vpx = vx[rmask] - np.interp(y[rmask], yg, np.nan_to_num(ucg))
        vpy = vy[rmask]
        kxx = Kg @ (m_r * vpx * vpx) / (L * ns)
        kyy = Kg @ (m_r * vpy * vpy) / (L * ns)
        kxy = Kg @ (m_r * vpx * vpy) / (L * ns)
        # Contact stress: each contact spread along its branch vector; weighted by the
        # fraction of its two ends inside the band (a top-hat average along x).
        c_s = cs[cmask]
        px = plate_x[c_s]
        xa, xb = ax[cmask], ax[cmask] - lx[cmask]
        in_a = ((px - xa) >= h_lo) & ((px - xa) <= h_hi)
        in_b = ((px - xb) >= h_lo) & ((px - xb) <= h_hi)
        wgt = 0.5 * (in_a.astype(float) + in_b.astype(float))
        Kl = line_kernel(yg, ay[cmask], ly[cmask], kind, kw)
        fxc, fyc, lxc, lyc = fx[cmask], fy[cmask], lx[cmask], ly[cmask]
        sxx = Kl @ (wgt * fxc * lxc) / (L * ns)
        syy = Kl @ (wgt * fyc * lyc) / (L * ns)
        sxy = Kl @ (wgt * 0.5 * (fxc * lyc + fyc * lxc)) / (L * ns)
        # Effective wall friction |sum f_x| / |sum f_y| on each wall (paper: 18 deg).
        wall = cb[cmask] == dem.WALL
        low, up = wall & (ay[cmask] < 0), wall & (ay[cmask] > 0)
        mu_lo = abs(np.sum((wgt * fxc)[low])) / max(abs(np.sum((wgt * fyc)[low])), 1e-12)
        mu_up = abs(np.sum((wgt * fxc)[up])) / max(abs(np.sum((wgt * fyc)[up])), 1e-12)
        # Stress fluctuations at the scale of a few grains, one snapshot at a time:
        # virial shear stress of the contacts whose midpoint lies in an l x l cell.
        # (in force/length units here; divided by the same bulk density as the mean
        # stresses after the loop, so std/mean ratios compare like with like)
        fl_std, fl_mean, fl_sy, fl_h = [], [], [], []
        mx = xa - 0.5 * lxc
        my = ay[cmask] - 0.5 * lyc
        for ell in scales:
            ncy = max(1, int(math.floor(2 * b / ell)))
            ncx = max(1, int(math.floor(L / ell)))
            hh = px - mx - h_lo
            iy = np.floor((my + b) / ell).astype(int)
            ix = np.floor(hh / ell).astype(int)
            ok = (iy >= 0) & (iy < ncy) & (ix >= 0) & (ix < ncx)
            s_local = np.searchsorted(s_in, c_s)
            cell = (s_local * ncx + ix) * ncy + iy
            ncell = ns * ncx * ncy
            tau_c = np.bincount(cell[ok], weights=(0.5 * (fxc * lyc + fyc * lxc))[ok],
                                minlength=ncell) / (ell * ell)
            sy_c = np.bincount(cell[ok], weights=(fyc * lyc)[ok], minlength=ncell) / (ell * ell)
            tau_c = tau_c.reshape(ns * ncx, ncy)
            sy_c = sy_c.reshape(ns * ncx, ncy)
            ycell = -b + ell * (np.arange(ncy) + 0.5)
            # Interpolate column statistics onto the common grid for storage.
            col_std = np.interp(yg, ycell, tau_c.std(axis=0))
            col_mean = np.interp(yg, ycell, tau_c.mean(axis=0))
            col_sy = np.interp(yg, ycell, sy_c.std(axis=0))
            dev = (tau_c - tau_c.mean(axis=0)) / max(float(np.mean(tau_c.std(axis=0))), 1e-12)
            fl_h.append(np.histogram(dev.ravel(), bins=hist_edges, density=True)[0])
            fl_std.append(col_std)
            fl_mean.append(col_mean)
            fl_sy.append(col_sy)
        for key, val in (("u", u), ("u_n", cnt), ("rho", rho), ("C", C_box),
                         ("C_kernel", C_k), ("ucg", ucg), ("sxx", sxx), ("syy", syy),
                         ("sxy", sxy), ("kxx", kxx), ("kyy", kyy), ("kxy", kxy),
                         ("flux", flux), ("mu_lower", mu_lo), ("mu_upper", mu_up),
                         ("fl_std", fl_std), ("fl_mean", fl_mean), ("fl_sy_std", fl_sy),
                         ("fl_hist", fl_h)):
            out[key].append(val)
    A = {k: np.array(v) for k, v in out.items()}
    # Kernel mass falling outside [-b, b] is lost next to the walls; renormalise the
    # kernel fields by the kernel's integral over the section (Shepard correction).
    inside = kernel_cdf(b - yg, kind, kw) - kernel_cdf(-b - yg, kind, kw)
    for key in ("rho", "C_kernel", "sxx", "syy", "sxy", "kxx", "kyy", "kxy"):
        A[key] = A[key] / inside
    rho_bulk = float(np.mean(A["rho"][:, np.abs(yg) <= b - 1]))
    unit = rho_bulk  # stresses in rho_bulk g d (g = d = 1 in simulation units)
    for key in ("fl_std", "fl_mean", "fl_sy_std"):
        A[key] = A[key] / unit
    sx = (A["sxx"] + A["kxx"]) / unit
    sy = (A["syy"] + A["kyy"]) / unit
    tau = (A["sxy"] + A["kxy"]) / unit
    nw = A["u"].shape[0]
    wdim, ydim, gdim = "window", "y_bin", "y"
    ds = xr.Dataset(
        {
            "u_window": var(A["u"], (wdim, ydim), "1",
                            "relative displacement dx/dX per window (velocity / plate speed)"),
            "count_window": var(A["u_n"], (wdim, ydim), "1", "grain records per bin"),
            "flux_window": var(A["flux"], (wdim,), "1",
                               "flux condition eq. 1: mass-weighted mean u in the band"),
            "rho_window": var(A["rho"] / rho_bulk, (wdim, gdim), "1",
                              "density over the band's bulk density"),
            "C_window": var(A["C"], (wdim, gdim), "1",
                            "concentration (area fraction) in a sliding box, experiment's way"),
            "C_kernel_window": var(A["C_kernel"], (wdim, gdim), "1",
                                   "concentration (area fraction), kernel coarse-grained"),
            "ucg_window": var(A["ucg"], (wdim, gdim), "1",
                              "kernel coarse-grained velocity over plate speed"),
            "sigma_x_window": var(sx, (wdim, gdim), "rho g d", "normal stress along the channel"),
            "sigma_y_window": var(sy, (wdim, gdim), "rho g d", "normal stress across the channel"),
            "tau_window": var(tau, (wdim, gdim), "rho g d", "shear stress sigma_xy"),
            "tau_kinetic_window": var(A["kxy"] / unit, (wdim, gdim), "rho g d",
                                      "kinetic part of the shear stress"),
            "wall_mu_lower_window": var(A["mu_lower"], (wdim,), "1",
                                        "effective friction |F_x|/|F_y| on the wall at y = -b"),
            "wall_mu_upper_window": var(A["mu_upper"], (wdim,), "1",
                                        "effective friction |F_x|/|F_y| on the wall at y = +b"),
            "tau_fluct_std_window": var(A["fl_std"], (wdim, "cell_size", gdim), "rho g d",
                                        "standard deviation of the cell shear stress "
                                        "(snapshots, cells of cell_size)"),
            "tau_cell_mean_window": var(A["fl_mean"], (wdim, "cell_size", gdim), "rho g d",
                                        "mean cell shear stress"),
            "sigma_y_fluct_std_window": var(A["fl_sy_std"], (wdim, "cell_size", gdim), "rho g d",
                                            "standard deviation of the cell normal stress "
                                            "sigma_y"),
            "tau_fluct_hist_window": var(A["fl_hist"], (wdim, "cell_size", "dev_bin"), "1",
                                         "pdf of (tau_cell - mean)/std"),
        },
        coords={
            "window": var(windows[:nw], (wdim,), "1", "index of the run's steady window"),
            "y_bin": var(yc, (ydim,), "d", "centre of the velocity bin across the channel",
                         bounds="y_bin_bounds"),
            "y": var(yg, (gdim,), "d", "position across the channel"),
            "cell_size": var(np.array(scales), ("cell_size",), "d",
                             "edge of the square cells for stress fluctuations"),
            "dev_bin": var(0.5 * (hist_edges[1:] + hist_edges[:-1]), ("dev_bin",), "1",
                           "normalised shear-stress deviation", bounds="dev_bin_bounds"),
        },
        attrs={"rho_bulk_sim": rho_bulk, "half_width": b, "tilt_deg": tilt},
    )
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


def combine(per_run: list[xr.Dataset], seeds: list[int], run_attrs: list[dict], p: dict):
    """Concatenate the windows of every seed of a scene and add means, errors, checks."""
    ds = xr.concat([d.assign_coords(window=np.arange(d.sizes["window"]) + 1000 * i)
                    for i, d in enumerate(per_run)], dim="window", combine_attrs="override")
    seed_w = np.concatenate([[s] * d.sizes["window"] for s, d in zip(seeds, per_run)])
    ds["seed"] = var(seed_w, ("window",), "1", "seed of the run the window comes from")
    ds["window"].attrs.update(units="1", long_name="window (1000 x run + index)")
    b = float(per_run[0].attrs["half_width"])
    tilt = float(per_run[0].attrs["tilt_deg"])
    names = {"u": "u_window", "C": "C_window", "C_kernel": "C_kernel_window",
             "rho": "rho_window", "ucg": "ucg_window", "sigma_x": "sigma_x_window",
             "sigma_y": "sigma_y_window", "tau": "tau_window",
             "tau_fluct_std": "tau_fluct_std_window", "sigma_y_fluct_std":
             "sigma_y_fluct_std_window", "tau_fluct_hist": "tau_fluct_hist_window",
             "wall_mu_lower": "wall_mu_lower_window", "wall_mu_upper": "wall_mu_upper_window",
             "flux": "flux_window"}
    for short, full in names.items():
        m, se = _mean_se(ds[full], seed_w)
        attrs = dict(ds[full].attrs)
        ds[short] = (m.dims, m.values, {**attrs, "long_name": attrs["long_name"] + " (mean)"})
        ds[short + "_se"] = (se.dims, se.values,
                             {**attrs, "long_name": "standard error of " + attrs["long_name"]})
    # Checks written into the dataset (DESIGN / issue: eq. 1, eq. 2/7, eq. 3).
    flux = float(ds["flux"])
    flux_ok = abs(flux - 1.0) <= p["flux_tol"]
    yg = ds["y"].values
    core = np.abs(yg) <= b - p["wall_exclusion"]
    slope = float(np.polyfit(yg[core], ds["tau"].values[core], 1)[0]) if core.sum() > 2 else math.nan
    expected = math.cos(math.radians(tilt))
    mom_err = abs(slope - expected) / expected
    sy = ds["sigma_y"].values[core]
    sy_spread = float((sy.max() - sy.min()) / sy.mean()) if core.any() else math.nan
    ds["flux_check"] = ((), int(flux_ok), {"units": "flag", "long_name":
                        f"1 if |mean flux - 1| <= {p['flux_tol']} (eq. 1), else unsteady"})
    ds["tau_slope"] = ((), slope, {"units": "1", "long_name":
                       "d tau/dy away from the walls (expected cos theta, eq. 2/7)"})
    ds["momentum_balance_error"] = ((), mom_err, {"units": "1", "long_name":
                                    "relative error of d tau/dy against cos theta"})
    ds["sigma_y_spread"] = ((), sy_spread, {"units": "1", "long_name":
                            "(max - min)/mean of sigma_y away from the walls (eq. 3: 0)"})
    mu_eff = 0.5 * (float(ds["wall_mu_lower"]) + float(ds["wall_mu_upper"]))
    ds["wall_friction_angle_deg"] = ((), math.degrees(math.atan(mu_eff)), {
        "units": "degree", "long_name": "effective wall friction angle atan(|tau|/sigma_y) "
        "from wall contact forces, mean of both walls"})
    ds["integral_u"] = ((), float(np.nansum(ds["u"].values) * p["bin_width"] / (2 * b)),
                        {"units": "1", "long_name": "int u dy / 2b from the binned profile"})
    ds.attrs.update({
        "title": f"chuteflow profiles, 2b = {2 * b:g}, tilt {tilt:g} deg",
        "half_width": b, "width": 2 * b, "tilt_deg": tilt, "seeds": ",".join(map(str, seeds)),
        "steady": int(flux_ok), "n_windows": int(ds.sizes["window"]),
        "variant": run_attrs[0]["variant"], "column": run_attrs[0]["column"],
        "inertial_number": float(np.nanmean([a["inertial_number"] for a in run_attrs])),
        "rho_bulk_sim": float(np.mean([d.attrs["rho_bulk_sim"] for d in per_run])),
    })
    return ds


RUN_VARS = ("record_sample", "x", "y", "dx", "contact_sample", "fx", "fy", "lx", "ly",
            "window_steady", "sample_travel")


def run(run_paths: list[str], cfg: dict, out_path: str, log=sys.stderr) -> None:
    """I/O edge of the profile stage: coarse-grain every seed's run, combine, write."""
    t0 = time.perf_counter()
    p = cfg["profile"]
    per_run, seeds, attrs, excluded = [], [], [], []
    for path in run_paths:
        r = open_dataset(path, stage="simulate", require=RUN_VARS)
        if not r.attrs.get("steady", 0) and not p["allow_unsteady"]:
            why = "jammed" if r.attrs.get("jammed", 0) else "never steady"
            print(f"[profile] {path}: {why}; excluded from the profile", file=log, flush=True)
            excluded.append(f"seed {r.attrs['seed']}: {why}")
            continue
        t1 = time.perf_counter()
        per_run.append(coarse_grain_run(r, p))
        print(f"[profile] {path}: {per_run[-1].sizes['window']} steady windows, "
              f"{time.perf_counter() - t1:.1f} s (DEM took {r.attrs['wall_seconds']:.1f} s)",
              file=log, flush=True)
        seeds.append(int(r.attrs["seed"]))
        attrs.append(dict(r.attrs))
    if not per_run:
        raise ProfileError(f"{run_paths}: no run of this scene reached steady state "
                           f"({'; '.join(excluded)}); nothing to report")
    ds = combine(per_run, seeds, attrs, p)
    ds.attrs["seeds_excluded"] = "; ".join(excluded) or "none"
    ds.attrs.update(provenance("profile", cfg, time.perf_counter() - t0,
                               runs=[str(x) for x in run_paths],
                               dem_wall_seconds=float(sum(a["wall_seconds"] for a in attrs))))
    write_dataset(ds, out_path)
