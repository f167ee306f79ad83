"""Nonlocal granular fluidity (NGF; Kamrin & Koval 2012, Henann & Kamrin 2013) across the bin.

    xi^2 g'' = g - g_loc,     xi = A d / sqrt(|mu - mu_s|)
    g_loc    = sqrt(P / (rho_s d^2)) (mu - mu_s) / (b_loc mu)   for mu > mu_s, else 0
    du/dy    = -sgn(tau) mu g,   int u dy = 2b (eq. 1)

with mu(y) = |tau|/P.  Stresses: the closed forms of eq. 3/8 (P taken as sigma_y =
tau_s / tan(phi), i.e. isotropic in-plane normal stress), or the DEM's measured
profiles (P = (sigma_x + sigma_y)/2).

Quasi-static limit (our plate-driven flow, inertial number ~3e-3).  Flowing material
sits at mu -> mu_s from above, and the mean stress ratio mu = |tau|/P peaks at the walls
(the Coulomb wall condition, eq. 3/8), so the local term g_loc can act only at the
walls: in the bulk mu < mu_s and xi^2 g'' = g.  We therefore take mu_s >= mu_wall and
represent the wall's local yielding by a wall fluidity, g(-b) = g(+b) = g_w (the
literature's alternative to zero gradient, here the one consistent with the limit).
The local-rheology constant b_loc and the plate speed then drop out: only the wall
fluidity amplitude g_w (in units of V/d, fitted linearly like the Eyring alpha), A and
mu_s - mu_wall remain -- three parameters against the Eyring model's two (alpha, dtau).
(A zero-gradient version with a local source fitted to our 2b = 16 profile drives
mu_s onto mu_wall and the source amplitude to infinity: the same wall-source limit,
but numerically degenerate.)

Regularisation: xi diverges where mu = mu_s (at the walls when mu_s = mu_wall); we use
mu_s - mu -> max(mu_s - mu, eps), eps = 1e-6 by default, which caps xi at 1000 A;
tests show the profile changes by < 1e-4 for eps in [1e-8, 1e-5].
The stage's reading and writing is chuteflow.stages.ngf.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from scipy import integrate, linalg

from ..core import lsq
from ..core.io import scalar, var
from ..fit.adapters import profile_dict
from .model import ModelError, stresses


def closed_form_mu_p(y, half_width, tilt_deg, phi_deg):
    tau, tau_s = stresses(y, half_width, tilt_deg, phi_deg)
    P = tau_s / math.tan(math.radians(phi_deg))
    if np.any(P <= 0):
        raise ModelError("ngf: non-positive pressure (tilt beyond the flow limit)")
    return tau, P


def fluidity(y, tau, P, A, mu_s, eps=1e-6, two_sided=False):
    """Fluidity shape G(y) for unit wall fluidity (g = g_w G): xi^2 G'' = G, G(+-b) = 1.

    two_sided: xi = A d / sqrt(|mu - mu_s|) on both sides of yield (a measured mu_s may lie
    below the wall's stress ratio; the local source is left out, the quasi-static limit in
    which the walls' fluidity drives the flow); otherwise xi is capped where mu >= mu_s."""
    y = np.asarray(y, float)
    n = len(y)
    h = y[1] - y[0]
    if not np.allclose(np.diff(y), h):
        raise ModelError("ngf.fluidity needs a uniform grid")
    mu = np.abs(tau) / P
    gap = np.abs(mu_s - mu) if two_sided else mu_s - mu
    inv_xi2 = np.maximum(gap, eps) / A ** 2
    # G'' - G/xi^2 = 0 in the interior, Dirichlet G = 1 at both walls.
    ab = np.zeros((3, n))
    ab[0, 1:] = 1.0 / h ** 2
    ab[1] = -2.0 / h ** 2 - inv_xi2
    ab[2, :-1] = 1.0 / h ** 2
    rhs = np.zeros(n)
    ab[1, 0] = ab[1, -1] = 1.0
    ab[0, 1] = 0.0      # row 0: G_0 = 1
    ab[2, -2] = 0.0     # row n-1: G_{n-1} = 1
    rhs[0] = rhs[-1] = 1.0
    return linalg.solve_banded((1, 1), ab, rhs), mu


def shape_profile(y, tau, P, A, mu_s, eps=1e-6, two_sided=False):
    """u(y) = 1 + c S(y): the zero-mean shape S for unit amplitude c."""
    G, mu = fluidity(y, tau, P, A, mu_s, eps, two_sided)
    dudy = -np.sign(tau) * mu * G
    s = integrate.cumulative_trapezoid(dudy, y, initial=0.0)
    return s - integrate.trapezoid(s, y) / (y[-1] - y[0])


def velocity_profile(y_out, half_width, tilt_deg, A, mu_s, c, phi_deg=18.0, n=801,
                     tau=None, P=None, y_in=None, eps=1e-6):
    """NGF u at the points y_out; closed-form stresses unless tau, P (at y_in) are given."""
    b = float(half_width)
    grid = np.linspace(-b, b, n)
    if tau is None:
        t, p = closed_form_mu_p(grid, b, tilt_deg, phi_deg)
    else:
        t, p = np.interp(grid, y_in, tau), np.interp(grid, y_in, P)
    if not (A > 0) or not (0 <= mu_s < 5):
        raise ModelError(f"ngf: need A > 0 and 0 <= mu_s < 5 (got A={A}, mu_s={mu_s})")
    u = 1.0 + c * shape_profile(grid, t, p, A, mu_s, eps)
    return np.interp(y_out, grid, u)


def local_fluidity(mu, P, mu_s, mu_2, i_0):
    """g_loc = gamma_dot_loc / mu = sqrt(P / rho_s d^2) I(mu) / mu, with the local law
    I(mu) = I_0 (mu - mu_s) / (mu_2 - mu) inverted from mu(I) (chuteflow.lab.rheology); 0 below
    yield, and capped just under mu_2 (where I diverges)."""
    mu = np.abs(np.asarray(mu, float))
    over = np.clip(mu - mu_s, 0.0, None)
    inertial = i_0 * over / np.maximum(mu_2 - mu, 1e-3 * (mu_2 - mu_s))
    return np.sqrt(np.asarray(P, float)) * inertial / np.maximum(mu, 1e-9)


def periodic_fluidity(y, mu, P, A, mu_s, mu_2, i_0, eps=1e-6):
    """The full NGF, xi^2 g'' = g - g_loc with xi = A d / sqrt(|mu - mu_s|), on a periodic
    uniform grid `y` (period n h): the fluidity g of a body-force-driven periodic cell."""
    y = np.asarray(y, float)
    n = len(y)
    h = y[1] - y[0]
    if not np.allclose(np.diff(y), h):
        raise ModelError("ngf.periodic_fluidity needs a uniform grid")
    if not A > 0:
        raise ModelError(f"ngf: need A > 0 (got {A})")
    k = np.maximum(np.abs(np.abs(mu) - mu_s), eps) / A ** 2   # 1 / xi^2
    M = np.zeros((n, n))
    i = np.arange(n)
    M[i, i] = -2.0 / h ** 2 - k
    M[i, (i + 1) % n] += 1.0 / h ** 2
    M[i, (i - 1) % n] += 1.0 / h ** 2
    return linalg.solve(M, -k * local_fluidity(mu, P, mu_s, mu_2, i_0))


def _binned(yc, bw, b, shape_grid, grid):
    off = (np.arange(9) + 0.5) / 9 - 0.5
    pts = np.clip(np.asarray(yc)[:, None] + bw * off[None, :], -b, b)
    return np.interp(pts, grid, shape_grid).mean(axis=1)


def _stresses_on(grid, p, phi_deg, stresses_from):
    if stresses_from == "measured":
        return np.interp(grid, p["y_stress"], p["tau"]), np.interp(grid, p["y_stress"], p["P"])
    return closed_form_mu_p(grid, p["half_width"], p["tilt_deg"], phi_deg)


MU_S_BOUNDS = (0.0, 3.0)
A_BOUNDS = (1e-3, 1e3)


def fit(profiles, phi_deg=18.0, n=801, stresses_from="closed_form"):
    """Fit A and mu_s (and each profile's amplitude c exactly) to measured profiles, with
    xi on both sides of yield (fluidity two_sided) and mu_s free within MU_S_BOUNDS, so
    that neither the walls' stress ratio nor a bound decides it.  One width barely
    identifies mu_s apart from A (the chi2 is nearly flat along a valley); several widths
    do (studies/rheology/README.md).  Raises if nothing converges."""
    prepared = []
    for p in profiles:
        grid = np.linspace(-p["half_width"], p["half_width"], n)
        t, P = _stresses_on(grid, p, phi_deg, stresses_from)
        ok = np.isfinite(p["u"]) & np.isfinite(p["u_se"])
        prepared.append((grid, t, P, p, ok))
    mu_max = max(float(np.max(np.abs(t) / P)) for _, t, P, _, _ in prepared)

    def per_profile(theta):
        A, mu_s = math.exp(theta[0]), float(theta[1])
        for grid, t, P, p, ok in prepared:
            S = shape_profile(grid, t, P, A, mu_s, two_sided=True)
            s = _binned(p["y"][ok], p.get("bin_width", 1.0), p["half_width"], S, grid)
            w = 1.0 / np.maximum(p["u_se"][ok], lsq.SE_FLOOR)
            o = p["u"][ok] - 1.0
            denom = np.sum((w * s) ** 2)
            yield s, o, w, (np.sum(w * w * s * o) / denom if denom > 0 else 0.0)

    def resid(theta):
        return np.concatenate([w * (c * s - o) for s, o, w, c in per_profile(theta)])

    lo = [math.log(A_BOUNDS[0]), MU_S_BOUNDS[0]]
    hi = [math.log(A_BOUNDS[1]), MU_S_BOUNDS[1]]
    starts = [[math.log(A0), m0] for A0 in (0.3, 1.0, 3.0) for m0 in (0.2, 0.3, 0.5, 1.0)]
    best = lsq.multistart(resid, starts, lo, hi, skip=(ModelError, ValueError, linalg.LinAlgError))
    if best is None:
        raise ModelError("ngf.fit: no start converged")
    cs = [c for *_, c in per_profile(best.x)]
    n_obs = sum(int(ok.sum()) for *_, ok in prepared)
    n_params = 2 + len(prepared)
    return {"A": float(math.exp(best.x[0])), "mu_s": float(best.x[1]), "c": float(cs[0]),
            "chi2_per_dof": float(2 * best.cost / max(1, n_obs - n_params)),
            "mu_max": mu_max, "at_bound": lsq.at_bound(best.x, lo, hi), "n_params": n_params}


def wall_slip_amplitude(pr: dict, shape_binned: np.ndarray) -> float:
    """The wall fluidity c of u = 1 + c S set by the scene's own wall slip: the DEM's u in
    the bins at both walls against the shape there (the one number NGF takes from the
    chute when A and mu_s are measured on the material)."""
    u, s = np.asarray(pr["u"], float), np.asarray(shape_binned, float)
    ends = [0, len(u) - 1]
    return float(np.mean([(u[k] - 1.0) / s[k] for k in ends if np.isfinite(u[k]) and s[k]]))


# --- the NGF stage's datasets (reading and writing: chuteflow.stages.ngf) --------------
def parameters_dataset(cal, p: dict, calibration: str = "", rheology=None) -> xr.Dataset:
    """A and mu_s (results/model/ngf_params.nc): measured on the material (`rheology`, the
    file `ngf.rheology` names: studies/rheology/) when `ngf.parameters` is measured, else
    fitted with the amplitude c at the calibration profile `cal`."""
    mu_wall = float(np.nanmax(np.abs(cal["tau"].values)
                              / (0.5 * (cal["sigma_x"].values + cal["sigma_y"].values))))
    if p.get("parameters", "fit") == "measured":
        if rheology is None:
            raise ModelError("ngf.parameters: measured needs the file ngf.rheology names")
        res = {"A": float(rheology["A"]), "mu_s": float(rheology["mu_s"]), "c": math.nan,
               "chi2_per_dof": math.nan, "mu_max": mu_wall, "n_params": 0,
               "at_bound": int(rheology["A_at_bound"]) or int(rheology["mu_s_at_bound"])}
        errs = {"A_se": float(rheology["A_se"]), "mu_s_se": float(rheology["mu_s_se"])}
        source = "measured on the material (ngf.rheology)"
    else:
        res = fit([profile_dict(cal, with_stresses=True)], p["phi_deg"], p["grid_points"],
                  p["stresses"])
        errs = {"A_se": math.nan, "mu_s_se": math.nan}
        source = "fitted at the calibration scene"
    return xr.Dataset({
        "A": scalar(res["A"], "1", "nonlocal amplitude A (xi = A d / sqrt|mu - mu_s|)"),
        "A_se": scalar(errs["A_se"], "1", "standard error of A (measured values only)"),
        "mu_s": scalar(res["mu_s"], "1", "static friction coefficient mu_s"),
        "mu_s_se": scalar(errs["mu_s_se"], "1", "standard error of mu_s (measured values only)"),
        "c": scalar(res["c"], "1", "wall fluidity g_w in units of V/d at the calibration scene "
                                    "(fitted only; predictions take each scene's wall slip)"),
        "chi2_per_dof": scalar(res["chi2_per_dof"], "1", "reduced chi-square of the fit"),
        "mu_max": scalar(res["mu_max"], "1", "largest stress ratio |tau|/P in the calibration bin"),
        "xi_wall": scalar(res["A"] / math.sqrt(max(abs(res["mu_s"] - res["mu_max"]), 1e-6)),
                          "d", "cooperativity length at the calibration wall, "
                               "A d / sqrt|mu_s - mu_wall|"),
        "n_params": scalar(res["n_params"], "1", "number of parameters fitted to the chute"),
        "at_bound": scalar(int(res["at_bound"]), "flag", "1: a parameter sits on a bound"),
    }, attrs={"title": "nonlocal granular fluidity parameters", "phi_deg": p["phi_deg"],
              "stresses": p["stresses"], "calibration": calibration,
              "parameters": p.get("parameters", "fit"), "source": source})


def _widths(y, u, b) -> tuple[float, float]:
    """beta (plug-parabola fit) and delta_10 of a binned profile; nan where they fail."""
    from ..fit.fits import FitError, defect_widths, fit_shear_zone

    ok = np.isfinite(u)
    try:
        beta = float(fit_shear_zone(np.asarray(y)[ok], np.asarray(u)[ok], b)["beta"])
    except FitError:
        beta = math.nan
    try:
        d10 = float(defect_widths(np.asarray(y)[ok], np.asarray(u)[ok], b)["delta_10"])
    except (FitError, ValueError):
        d10 = math.nan
    return beta, d10


def predict_scene(d, A: float, mu_s: float, p: dict) -> dict:
    """The NGF profile of one scene (bin-averaged, with the stresses of ngf.stresses and
    the wall fluidity of its own wall slip), its rms error against the DEM's, and beta and
    delta_10 of both."""
    pr = profile_dict(d, with_stresses=True)
    b = pr["half_width"]
    grid = np.linspace(-b, b, p["grid_points"])
    t, P = _stresses_on(grid, pr, p["phi_deg"], p["stresses"])
    S = _binned(pr["y"], pr["bin_width"], b, shape_profile(grid, t, P, A, mu_s, two_sided=True),
                grid)
    c = wall_slip_amplitude(pr, S)
    u = 1.0 + c * S
    ok = np.isfinite(pr["u"])
    beta, d10 = _widths(pr["y"], u, b)
    beta_dem, d10_dem = _widths(pr["y"], pr["u"], b)
    return {"u": u, "rms": float(np.sqrt(np.mean((u - pr["u"])[ok] ** 2))), "c": c,
            "beta": beta, "delta_10": d10, "beta_dem": beta_dem, "delta_10_dem": d10_dem}


def predictions_dataset(par, eyr, profs: list, labels: list[str], p: dict) -> xr.Dataset:
    """NGF predictions of every scene (profiles `profs`, names `labels`) with the
    parameters `par`, their rms errors beside the Eyring model's `eyr`, and beta and
    delta_10 of prediction and DEM (results/model/ngf_predictions.nc)."""
    A, mu_s = float(par["A"]), float(par["mu_s"])
    nmax = max(d.sizes["y_bin"] for d in profs)
    U = np.full((len(profs), nmax), np.nan)
    rows = []
    eyr_names = [str(s) for s in eyr["scene"].values]
    for i, (d, name) in enumerate(zip(profs, labels)):
        r = predict_scene(d, A, mu_s, p)
        U[i, :len(r["u"])] = r["u"]
        r["rms_e"] = (float(eyr["rms_error"].values[eyr_names.index(name)])
                      if name in eyr_names else math.nan)
        rows.append(r)
    col = {k: [r[k] for r in rows] for k in rows[0] if k != "u"}
    n_fit = int(par["n_params"])
    return xr.Dataset({
        "u_ngf": var(U, ("scene", "k"), "1", "NGF prediction (bin-averaged)"),
        "rms_error_ngf": var(col["rms"], ("scene",), "1", "rms error of the NGF prediction"),
        "rms_error_eyring": var(col["rms_e"], ("scene",), "1", "rms error of the Eyring (eq. 4) prediction"),
        "c": var(col["c"], ("scene",), "1", "wall fluidity from the scene's wall slip"),
        "beta_ngf": var(col["beta"], ("scene",), "d", "beta of the NGF profile (plug-parabola fit)"),
        "delta_10_ngf": var(col["delta_10"], ("scene",), "d", "delta_10 of the NGF profile"),
        "beta_dem": var(col["beta_dem"], ("scene",), "d", "beta of the DEM profile, fitted the same way"),
        "delta_10_dem": var(col["delta_10_dem"], ("scene",), "d", "delta_10 of the DEM profile"),
        "width": var([float(d.attrs["width"]) for d in profs], ("scene",), "d", "bin width 2b"),
        "tilt_deg": var([float(d.attrs["tilt_deg"]) for d in profs], ("scene",), "degree", "tilt"),
    }, coords={"scene": var(labels, ("scene",), "1", "scene group"),
               "k": var(np.arange(nmax), ("k",), "1", "bin index from the lower wall")},
       attrs={"title": "NGF predictions beside the stress-fluctuation model", "A": A,
              "mu_s": mu_s, "n_params_ngf": n_fit, "n_params_eyring": 2,
              "ngf_parameters": str(par.attrs.get("parameters", "fit")),
              "ngf_stresses": p["stresses"], "ngf_at_bound": int(par["at_bound"]),
              "calibration": str(par.attrs["calibration"]).rsplit("/", 1)[-1][:-3]})
