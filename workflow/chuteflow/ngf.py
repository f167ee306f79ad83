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

from . import lsq
from .adapters import profile_dict
from .io import scalar, var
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
    I(mu) = I_0 (mu - mu_s) / (mu_2 - mu) inverted from mu(I) (chuteflow.rheology); 0 below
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


def fit(profiles, phi_deg=18.0, n=801, stresses_from="closed_form"):
    """Fit A, mu_s (and c exactly) to measured profiles; raises if nothing converges."""
    prepared = []
    for p in profiles:
        b = p["half_width"]
        grid = np.linspace(-b, b, n)
        if stresses_from == "measured":
            t, P = np.interp(grid, p["y_stress"], p["tau"]), np.interp(grid, p["y_stress"], p["P"])
        else:
            t, P = closed_form_mu_p(grid, b, p["tilt_deg"], phi_deg)
        ok = np.isfinite(p["u"]) & np.isfinite(p["u_se"])
        prepared.append((grid, t, P, p, ok))

    mu_max = max(float(np.max(np.abs(t) / P)) for _, t, P, _, _ in prepared)

    def design(theta):
        A, mu_s = math.exp(theta[0]), mu_max + math.exp(theta[1])
        cols, obs, w = [], [], []
        for grid, t, P, p, ok in prepared:
            S = shape_profile(grid, t, P, A, mu_s)
            cols.append(_binned(p["y"][ok], p.get("bin_width", 1.0), p["half_width"], S, grid))
            obs.append(p["u"][ok] - 1.0)
            w.append(1.0 / np.maximum(p["u_se"][ok], lsq.SE_FLOOR))
        return np.concatenate(cols), np.concatenate(obs), np.concatenate(w)

    def resid(theta):
        s, o, w = design(theta)
        denom = np.sum((w * s) ** 2)
        c = np.sum(w * w * s * o) / denom if denom > 0 else 0.0
        return w * (c * s - o)

    lo, hi = [math.log(1e-3), math.log(1e-7)], [math.log(1e3), math.log(2.0)]
    starts = [[math.log(A0), math.log(d0)] for A0 in (0.3, 1.0, 3.0) for d0 in (1e-4, 1e-2, 0.1)]
    best = lsq.multistart(resid, starts, lo, hi, skip=(ModelError, ValueError, linalg.LinAlgError))
    if best is None:
        raise ModelError("ngf.fit: no start converged")
    s, o, w = design(best.x)
    c = float(np.sum(w * w * s * o) / np.sum((w * s) ** 2))
    dof = max(1, len(o) - 3)
    at_bound = lsq.at_bound(best.x, lo, hi)
    return {"A": float(math.exp(best.x[0])), "mu_s": float(mu_max + math.exp(best.x[1])),
            "c": c, "chi2_per_dof": float(2 * best.cost / dof), "mu_max": mu_max,
            "at_bound": at_bound, "n_params": 3}


# --- the NGF stage's datasets (reading and writing: chuteflow.stages.ngf) --------------
def parameters_dataset(cal, p: dict, calibration: str = "") -> xr.Dataset:
    """A, mu_s and the wall fluidity c fitted at the calibration profile `cal`
    (results/model/ngf_params.nc)."""
    res = fit([profile_dict(cal, with_stresses=True)], p["phi_deg"], p["grid_points"], p["stresses"])
    return xr.Dataset({
        "A": scalar(res["A"], "1", "nonlocal amplitude A (xi = A d / sqrt|mu - mu_s|)"),
        "mu_s": scalar(res["mu_s"], "1", "static friction coefficient mu_s"),
        "c": scalar(res["c"], "1", "wall fluidity g_w in units of V/d (quasi-static limit)"),
        "chi2_per_dof": scalar(res["chi2_per_dof"], "1", "reduced chi-square of the fit"),
        "mu_max": scalar(res["mu_max"], "1", "largest stress ratio |tau|/P in the calibration bin"),
        "xi_wall": scalar(res["A"] / math.sqrt(max(res["mu_s"] - res["mu_max"], 1e-6)), "d",
                          "cooperativity length at the wall, A d / sqrt(mu_s - mu_wall): the "
                          "combination the data identify when A and mu_s run off together"),
        "n_params": scalar(3, "1", "number of fitted parameters"),
        "at_bound": scalar(int(res["at_bound"]), "flag", "1: a parameter sits on a bound"),
    }, attrs={"title": "nonlocal granular fluidity parameters", "phi_deg": p["phi_deg"],
              "stresses": p["stresses"], "calibration": calibration})


def predict_scene(d, A: float, mu_s: float, c: float, p: dict) -> tuple[np.ndarray, float]:
    """The NGF profile of one scene (bin-averaged, with the stresses of ngf.stresses) and
    its rms error against the DEM's."""
    pr = profile_dict(d, with_stresses=True)
    b = pr["half_width"]
    grid = np.linspace(-b, b, p["grid_points"])
    if p["stresses"] == "measured":
        t = np.interp(grid, pr["y_stress"], pr["tau"])
        P = np.interp(grid, pr["y_stress"], pr["P"])
    else:
        t, P = closed_form_mu_p(grid, b, pr["tilt_deg"], p["phi_deg"])
    u = 1.0 + c * _binned(pr["y"], pr["bin_width"], b, shape_profile(grid, t, P, A, mu_s), grid)
    ok = np.isfinite(pr["u"])
    return u, float(np.sqrt(np.mean((u - pr["u"])[ok] ** 2)))


def predictions_dataset(par, eyr, profs: list, labels: list[str], p: dict) -> xr.Dataset:
    """NGF predictions of every scene (profiles `profs`, names `labels`) with the
    parameters `par`, their rms errors beside the Eyring model's `eyr`
    (results/model/ngf_predictions.nc)."""
    A, mu_s, c = float(par["A"]), float(par["mu_s"]), float(par["c"])
    nmax = max(d.sizes["y_bin"] for d in profs)
    U = np.full((len(profs), nmax), np.nan)
    rms, rms_e = [], []
    eyr_names = [str(s) for s in eyr["scene"].values]
    for i, (d, name) in enumerate(zip(profs, labels)):
        u, err = predict_scene(d, A, mu_s, c, p)
        U[i, :len(u)] = u
        rms.append(err)
        rms_e.append(float(eyr["rms_error"].values[eyr_names.index(name)])
                     if name in eyr_names else math.nan)
    return xr.Dataset({
        "u_ngf": var(U, ("scene", "k"), "1", "NGF prediction (bin-averaged)"),
        "rms_error_ngf": var(rms, ("scene",), "1", "rms error of the NGF prediction"),
        "rms_error_eyring": var(rms_e, ("scene",), "1", "rms error of the Eyring (eq. 4) prediction"),
        "width": var([float(d.attrs["width"]) for d in profs], ("scene",), "d", "bin width 2b"),
        "tilt_deg": var([float(d.attrs["tilt_deg"]) for d in profs], ("scene",), "degree", "tilt"),
    }, coords={"scene": var(labels, ("scene",), "1", "scene group"),
               "k": var(np.arange(nmax), ("k",), "1", "bin index from the lower wall")},
       attrs={"title": "NGF predictions beside the stress-fluctuation model", "A": A,
              "mu_s": mu_s, "c": c, "n_params_ngf": 3, "n_params_eyring": 2,
              "calibration": str(par.attrs["calibration"]).rsplit("/", 1)[-1][:-3]})
