"""The material's own friction law, mu(I) and phi(I), from simple-shear cells.

A run (chuteflow.engines.lammps.shear_cell) samples the stresses of a homogeneously sheared,
pressure-controlled periodic cell.  Here: one run's file, its steady-state means with block
errors, and the fit of the series to the local rheology of GDR MiDi (2004) / Jop et al.
(2006),

    mu(I)  = mu_s + (mu_2 - mu_s) / (1 + I_0 / I),      phi(I) = phi_max - a_phi I,

with I = gamma_dot d / sqrt(P / rho_s) from the measured shear rate and pressure.  The
fit reports when a parameter sits on its bound (`*_at_bound`).  The series and its
provenance: studies/rheology/.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from scipy import optimize

from ..core.io import provenance, scalar, var, write_dataset

STRESS = "rho_s g d"


def cell_name(cell: dict, contact: dict) -> str:
    """A run's id from what sets its physics: pressure, inertial number, kn, seed."""
    return (f"P{cell['pressure']:g}_I{cell['inertial_number']:g}_kn{contact['kn']:g}"
            f"_s{cell['seed']}")


def run_cell(cell: dict, contact: dict, path, progress=None) -> xr.Dataset:
    """Run one shear cell and write its samples to `path` (netCDF, atomically)."""
    from ..engines.lammps.library import run_closed
    from ..engines.lammps.shear_cell import ShearCell, ShearRun

    spec, numerics, out, seconds = run_closed(ShearCell, ShearRun, cell, contact, progress)
    ds = samples_dataset(out, spec, numerics)
    ds.attrs.update(provenance("rheology_cell", {"cell": cell, "contact": contact},
                               seconds,
                               stepping_seconds=float(out["wall_seconds"])))
    write_dataset(ds, path)
    return ds


def kolmogorov_name(cell: dict, contact: dict) -> str:
    return (f"kolmogorov_P{cell['pressure']:g}_mu{cell['mu_max']:g}_kn{contact['kn']:g}"
            f"_s{cell['seed']}")


def run_kolmogorov(cell: dict, contact: dict, path, progress=None) -> xr.Dataset:
    """Run one creep cell (chuteflow.engines.lammps.shear_cell.KolmogorovCell) and write its
    block-averaged profiles across y to `path`."""
    from ..engines.lammps.library import run_closed
    from ..engines.lammps.shear_cell import KolmogorovCell, KolmogorovRun

    spec, _, out, seconds = run_closed(KolmogorovCell, KolmogorovRun, cell, contact,
                                       progress)
    dims = ("block", "y")
    height = float(np.mean(out["height"]))
    ds = xr.Dataset({
        "u": var(out["u"], dims, "sqrt(g d)", "mean velocity along the force"),
        "p_xx": var(out["p_xx"], dims, STRESS, "contact normal stress along x"),
        "p_yy": var(out["p_yy"], dims, STRESS, "contact normal stress along y"),
        "tau": var(out["tau"], dims, STRESS, "contact shear stress"),
        "fraction": var(out["fraction"], dims, "1", "solid area fraction"),
        "force_amplitude": scalar(out["force_amplitude"], "1",
                                  "body force amplitude f_0 (in units of g)"),
        "height": scalar(height, "d", "mean cell height L_y"),
        "target_pressure": scalar(spec.pressure, STRESS, "target contact p_yy"),
        "mu_max": scalar(spec.mu_max, "1", "imposed shear stress amplitude over P"),
    }, coords={"y": var(out["y"] * height, ("y",), "d", "height in the cell (bin centre)")})
    ds.attrs.update(provenance("rheology_kolmogorov", {"cell": cell, "contact": contact},
                               seconds,
                               stepping_seconds=float(out["wall_seconds"])))
    write_dataset(ds, path)
    return ds


def samples_dataset(out: dict, spec, numerics) -> xr.Dataset:
    """A run's samples as a self-describing dataset (stresses: compression positive)."""
    dims = ("sample",)
    d = {
        "strain": var(out["strain"], dims, "1", "accumulated shear strain"),
        "p_xx": var(out["pxx"] + out["kxx"], dims, STRESS, "normal stress along the flow"),
        "p_yy": var(out["pyy"] + out["kyy"], dims, STRESS, "normal stress across the flow"),
        "tau": var(-(out["pxy"] + out["kxy"]), dims, STRESS, "shear stress"),
        "kinetic_yy": var(out["kyy"], dims, STRESS,
                          "kinetic part of p_yy (fluctuations about the linear profile)"),
        "fraction": var(out["fraction"], dims, "1", "solid area fraction"),
        "shear_rate": var(out["profile_rate"], dims, "sqrt(g/d)",
                          "shear rate of the grains' velocity profile (linear fit)"),
        "imposed_shear_rate": scalar(spec.shear_rate, "sqrt(g/d)",
                                     "shear rate imposed by the Lees-Edwards box"),
        "target_pressure": scalar(spec.pressure, STRESS, "target contact p_yy"),
        "settle_strain": scalar(spec.settle_strain, "1",
                                "strain before the steady-state averages start"),
        "kn": scalar(numerics.kn, "rho_s g d", "normal contact stiffness (per d of overlap)"),
        "n_grains": scalar(spec.n_grains, "1", "number of grains"),
    }
    return xr.Dataset(d)


def block_mean(x: np.ndarray, n_blocks: int = 5) -> tuple[float, float]:
    """Mean and its standard error from `n_blocks` contiguous blocks (correlated series)."""
    x = np.asarray(x, float)
    blocks = np.array([b.mean() for b in np.array_split(x, n_blocks)])
    return float(x.mean()), float(blocks.std(ddof=1) / math.sqrt(n_blocks))


def steady_means(ds: xr.Dataset, n_blocks: int = 5) -> dict:
    """mu = tau / P (P the in-plane mean pressure), mu_yy = tau / p_yy, I, phi, P and
    their block errors over the steady part (strain > settle)."""
    keep = ds["strain"].values > float(ds["settle_strain"])
    p_yy = ds["p_yy"].values[keep]
    # the in-plane mean pressure, as the NGF stage takes P = (sigma_x + sigma_y) / 2
    p = 0.5 * (ds["p_xx"].values[keep] + p_yy)
    tau = ds["tau"].values[keep]
    rate = ds["shear_rate"].values[keep]
    res = {}
    for name, series in (("pressure", p), ("fraction", ds["fraction"].values[keep]),
                         ("shear_rate", rate), ("tau", tau)):
        res[name], res[f"{name}_se"] = block_mean(series, n_blocks)
    # ratios of means, errors from the blocks of the ratio (strongly correlated tau and P)
    res["mu"], res["mu_se"] = _ratio(tau, p, n_blocks)
    res["mu_yy"], res["mu_yy_se"] = _ratio(tau, p_yy, n_blocks)
    res["normal_stress_ratio"], res["normal_stress_ratio_se"] = _ratio(
        ds["p_xx"].values[keep], p_yy, n_blocks)
    res["inertial_number"], res["inertial_number_se"] = _ratio(rate, np.sqrt(p), n_blocks)
    res["homogeneity"] = float(res["shear_rate"] / float(ds["imposed_shear_rate"]))
    return res


def _ratio(a, b, n_blocks):
    blocks = [x.mean() / y.mean() for x, y in zip(np.array_split(a, n_blocks),
                                                 np.array_split(b, n_blocks))]
    return float(a.mean() / b.mean()), float(np.std(blocks, ddof=1) / math.sqrt(n_blocks))


def mu_of_i(inertial, mu_s, mu_2, i_0):
    inertial = np.asarray(inertial, float)
    return mu_s + (mu_2 - mu_s) / (1.0 + i_0 / inertial)


MU_BOUNDS = {"mu_s": (0.0, 1.0), "mu_2": (0.0, 2.0), "i_0": (1e-4, 10.0)}


def fit_mu_i(inertial, mu, mu_se) -> dict:
    """Weighted least squares of mu(I); the parameters, their standard errors (scaled by
    sqrt(chi2/dof) when the points scatter more than their errors), chi2/dof and which
    parameter sits on its bound (MU_BOUNDS)."""
    inertial, mu, mu_se = (np.asarray(v, float) for v in (inertial, mu, mu_se))
    if len(inertial) < 4:
        raise ValueError(f"fit_mu_i needs >= 4 points, got {len(inertial)}")
    names = ("mu_s", "mu_2", "i_0")
    lo = [MU_BOUNDS[n][0] for n in names]
    hi = [MU_BOUNDS[n][1] for n in names]
    p0 = [float(mu.min()), float(mu.max()) + 0.1, 0.1]
    p0 = [min(max(v, a + 1e-6), b - 1e-6) for v, a, b in zip(p0, lo, hi)]
    popt, pcov = optimize.curve_fit(mu_of_i, inertial, mu, p0=p0, sigma=mu_se,
                                    absolute_sigma=True, bounds=(lo, hi))
    resid = (mu - mu_of_i(inertial, *popt)) / mu_se
    dof = max(len(mu) - 3, 1)
    chi2_dof = float(np.sum(resid ** 2) / dof)
    err = np.sqrt(np.diag(pcov) * max(chi2_dof, 1.0))
    out = {"chi2_dof": chi2_dof}
    for n, v, e, a, b in zip(names, popt, err, lo, hi):
        out[n], out[f"{n}_se"] = float(v), float(e)
        out[f"{n}_at_bound"] = int(bool(np.isclose(v, a, rtol=1e-3, atol=1e-6)
                                        or np.isclose(v, b, rtol=1e-3, atol=1e-6)))
    return out


def fit_phi_i(inertial, phi, phi_se) -> dict:
    """phi(I) = phi_max - a_phi I, weighted."""
    w = 1.0 / np.asarray(phi_se, float) ** 2
    A = np.column_stack([np.ones_like(inertial), -np.asarray(inertial, float)])
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * np.asarray(phi, float)))
    return {"phi_max": float(coef[0]), "phi_max_se": float(math.sqrt(cov[0, 0])),
            "a_phi": float(coef[1]), "a_phi_se": float(math.sqrt(cov[1, 1]))}


def rheology_dataset(points: list[dict], mu_fit: dict, phi_fit: dict, params: dict,
                     wall_seconds: float = 0.0) -> xr.Dataset:
    """The series (one row a run) and the fitted law, for the model stage to read
    (`mu_s`, `mu_2`, `i_0` and their errors)."""
    dims = ("run",)
    cols = {k: np.array([p[k] for p in points]) for k in points[0] if k != "name"}
    d = {"run_name": (dims, np.array([p["name"] for p in points]),
                      {"long_name": "shear-cell run id", "units": "1"})}
    units = {"pressure": STRESS, "tau": STRESS, "shear_rate": "sqrt(g/d)"}
    for k, v in cols.items():
        base = k.removesuffix("_se")
        d[k] = var(v, dims, units.get(base, "1"), k.replace("_", " "))
    for k, v in {**mu_fit, **phi_fit}.items():
        flag = k.endswith("_at_bound")
        d[k] = scalar(v, "flag" if flag else "1",
                      ("1 if the fit's " + k[:-9] + " sits on its bound") if flag else k)
    ds = xr.Dataset(d)
    ds.attrs.update(provenance("rheology", params, wall_seconds))
    return ds


# --- the creep test: the nonlocal amplitude A (studies/rheology/) -----------------------
def kolmogorov_profile(ds: xr.Dataset) -> dict:
    """A creep cell's block means: u, its shear rate (periodic central difference) with
    block errors, the shear stress as its first harmonic (the body force is one harmonic),
    and the in-plane mean pressure."""
    y = ds["y"].values
    n_blocks = ds.sizes["block"]
    u_b = ds["u"].values
    h = float(y[1] - y[0])
    rate_b = (np.roll(u_b, -1, axis=1) - np.roll(u_b, 1, axis=1)) / (2 * h)
    height = float(ds["height"])
    phase = 2 * math.pi * y / height
    tau = ds["tau"].values.mean(axis=0)
    basis = np.column_stack([np.ones_like(y), np.cos(phase), np.sin(phase)])
    coef, *_ = np.linalg.lstsq(basis, tau, rcond=None)
    P = 0.5 * (ds["p_xx"].values + ds["p_yy"].values).mean(axis=0)
    return {"y": y, "u": u_b.mean(0), "rate": rate_b.mean(0),
            "rate_se": rate_b.std(axis=0, ddof=1) / math.sqrt(n_blocks),
            "tau": basis @ coef, "tau_measured": tau, "P": P, "height": height}


def predicted_rate(prof: dict, A: float, mu_s: float, mu_2: float, i_0: float,
                   refine: int = 4) -> np.ndarray:
    """NGF's shear rate |mu| g at the profile's bins (chuteflow.theory.ngf.periodic_fluidity),
    signed as the measured stress."""
    from ..theory import ngf

    y, h = prof["y"], float(prof["y"][1] - prof["y"][0])
    n = len(y) * refine
    fine = y[0] - 0.5 * h + (np.arange(n) + 0.5) * h / refine
    period = len(y) * h
    tau = np.interp(fine, y, prof["tau"], period=period)
    P = np.interp(fine, y, prof["P"], period=period)
    mu = tau / P
    g = ngf.periodic_fluidity(fine, mu, P, A, mu_s, mu_2, i_0)
    rate = (np.abs(mu) * g * np.sign(tau)).reshape(len(y), refine).mean(axis=1)
    sign = np.sign(np.sum(prof["rate"] * prof["tau"])) or 1.0
    return sign * rate


def fit_nonlocal_amplitude(profs: list[dict], mu_s: float, mu_2: float, i_0: float,
                           bounds=(0.02, 20.0)) -> dict:
    """A by least squares of the measured shear rate against NGF's (periodic cell, full
    local law from the fitted mu(I), every other number measured), all profiles at once;
    A's error from chi2 + 1 scaled by chi2/dof when the fit is worse than its noise."""
    def chi2(log_a):
        a = math.exp(log_a)
        return float(sum(np.sum(((p["rate"] - predicted_rate(p, a, mu_s, mu_2, i_0))
                                 / np.maximum(p["rate_se"], 1e-9)) ** 2) for p in profs))

    grid = np.linspace(math.log(bounds[0]), math.log(bounds[1]), 41)
    vals = [chi2(g) for g in grid]
    k = int(np.argmin(vals))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    res = optimize.minimize_scalar(chi2, bounds=(lo, hi), method="bounded")
    best = float(res.x)
    dof = max(sum(len(p["y"]) for p in profs) - 1, 1)
    c_min = float(res.fun)
    scale = max(c_min / dof, 1.0)
    # the log A where chi2 rises by scale (one sigma), on each side
    target = c_min + scale

    def side(direction):
        step, x = 0.01, best
        while abs(x - best) < 5.0:
            x += direction * step
            if chi2(x) > target:
                return x
            step *= 1.3
        return best + direction * 5.0

    a = math.exp(best)
    a_lo, a_hi = math.exp(side(-1)), math.exp(side(+1))
    return {"A": a, "A_lo": a_lo, "A_hi": a_hi, "A_se": 0.5 * (a_hi - a_lo),
            "chi2_dof": c_min / dof,
            "A_at_bound": int(np.isclose(best, grid[0]) or np.isclose(best, grid[-1]))}
