"""The stress-fluctuation model (paper sections V-VI).

    du/dy = -sgn(tau) alpha exp(-(tau_s - |tau|) / dtau)            (eq. 4)

with the flow-rate condition  int_{-b}^{b} u dy = 2b                (eq. 1).

Closed forms.  With the stresses of eq. 8 the barrier tau_s - |tau| is linear on
each side of y0 = tan(theta) tan(phi) b:
    y > y0:  (b - y) s_p dtau,   s_p = (cos th + tan phi sin th) / dtau = S_+
    y < y0:  (b + y) s_m dtau,   s_m = (cos th - tan phi sin th) / dtau = -S_-
Integrating from y0 gives eq. 9-10 rewritten so that every exponential has a
non-positive argument and the 1/S_- poles cancel analytically:
    u(y) = u0 - alpha (y0 - y) e^{-s_m (y + b)} p(s_m (y0 - y))     (y < y0)
    u(y) = u0 - alpha (y - y0) e^{-s_p (b - y)} p(s_p (y - y0))     (y > y0)
    u0   = 1 + alpha [L_m^2 q(s_m L_m) + L_p^2 q(s_p L_p)] / (2b)
with p(c) = (1 - e^-c)/c, q(a) = (1 - e^-a - a e^-a)/a^2, L_m = y0 + b, L_p = b - y0.
At theta = 0 this is exactly eq. 6; it stays finite for b/dtau -> infinity and is
continuous as s_m -> 0 (theta -> 90 deg - phi), beyond which no flow is possible.
The stage's reading and writing is chuteflow.stages.model.
"""
from __future__ import annotations

import math

import numpy as np
import xarray as xr
from scipy import integrate, optimize

from ..core import lsq, paper
from ..core.io import scalar, var
from ..fit.adapters import profile_dict, usable


class ModelError(ValueError):
    """Parameters outside the model's domain (e.g. tilt beyond the flow limit)."""


def _p(c):
    """(1 - e^-c)/c, stable near 0 (c >= 0)."""
    c = np.asarray(c, float)
    small = np.abs(c) < 1e-8
    safe = np.where(small, 1.0, c)
    return np.where(small, 1.0 - c / 2.0, -np.expm1(-safe) / safe)


def _q(a):
    """(1 - e^-a - a e^-a)/a^2, stable near 0 (-> 1/2) and for large a (-> 1/a^2)."""
    a = np.asarray(a, float)
    small = np.abs(a) < 1e-3
    safe = np.where(small, 1.0, a)
    direct = (-np.expm1(-safe) - safe * np.exp(-safe)) / safe ** 2
    series = 0.5 - a / 3.0 + a ** 2 / 8.0 - a ** 3 / 30.0
    return np.where(small, series, direct)


def check_domain(half_width, tilt_deg, alpha, dtau, phi_deg):
    if not (half_width > 0):
        raise ModelError(f"half_width must be > 0, got {half_width}")
    if not (alpha > 0 and np.isfinite(alpha)):
        raise ModelError(f"alpha must be finite and > 0, got {alpha}")
    if not (dtau > 0 and np.isfinite(dtau)):
        raise ModelError(f"dtau must be finite and > 0, got {dtau}")
    if not (0 <= phi_deg < 90):
        raise ModelError(f"phi_deg must be in [0, 90), got {phi_deg}")
    limit = 90.0 - phi_deg
    if not (0 <= tilt_deg <= limit):
        raise ModelError(
            f"tilt_deg = {tilt_deg:g} is beyond the model's flow limit 90 - phi = {limit:g} deg "
            "(tau_s - |tau| would be negative at the lower wall: no quasi-static flow)")


def slopes(tilt_deg, dtau, phi_deg):
    th, ph = math.radians(tilt_deg), math.radians(phi_deg)
    s_p = (math.cos(th) + math.tan(ph) * math.sin(th)) / dtau
    s_m = max(0.0, (math.cos(th) - math.tan(ph) * math.sin(th)) / dtau)
    return s_p, s_m


def velocity_profile(y, half_width, tilt_deg=0.0, alpha=paper.ALPHA, dtau=paper.DTAU, phi_deg=paper.PHI_DEG):
    """u(y) from the closed forms (eq. 6 for theta = 0, eq. 9-10 otherwise)."""
    check_domain(half_width, tilt_deg, alpha, dtau, phi_deg)
    y = np.asarray(y, float)
    b = float(half_width)
    s_p, s_m = slopes(tilt_deg, dtau, phi_deg)
    y0 = min(b, math.tan(math.radians(tilt_deg)) * math.tan(math.radians(phi_deg)) * b)
    L_m, L_p = y0 + b, b - y0
    u0 = 1.0 + alpha * (L_m ** 2 * _q(s_m * L_m) + L_p ** 2 * _q(s_p * L_p)) / (2.0 * b)
    left = y < y0
    dl = np.where(left, y0 - y, 0.0)
    dr = np.where(left, 0.0, y - y0)
    u_left = u0 - alpha * dl * np.exp(-s_m * np.clip(y + b, 0, None)) * _p(s_m * dl)
    u_right = u0 - alpha * dr * np.exp(-s_p * np.clip(b - y, 0, None)) * _p(s_p * dr)
    return np.where(left, u_left, u_right)


def stresses(y, half_width, tilt_deg=0.0, phi_deg=paper.PHI_DEG):
    """Mean shear stress tau and yield stress tau_s across the bin (eq. 3 and 8)."""
    th, ph = math.radians(tilt_deg), math.radians(phi_deg)
    y = np.asarray(y, float)
    tau = math.cos(th) * y - math.tan(ph) * math.sin(th) * half_width
    tau_s = math.cos(th) * half_width - math.tan(ph) * math.sin(th) * y
    return tau, tau_s


def solve_profile(y, tau, tau_s, alpha, dtau, n_fine=4001):
    """Numerical solution of eq. 4 + eq. 1 for arbitrary tau(y), tau_s(y).

    `tau` and `tau_s` are sampled at the (increasing) points `y`, which span the
    section [-b, b]; they are interpolated linearly on a fine grid that contains
    the zero of tau, integrated with Simpson's rule, and the constant is fixed by
    the flow-rate condition over [y[0], y[-1]].
    """
    y = np.asarray(y, float)
    tau = np.asarray(tau, float)
    tau_s = np.asarray(tau_s, float)
    if not (np.all(np.diff(y) > 0)):
        raise ModelError("solve_profile: y must be strictly increasing")
    if not (alpha > 0 and dtau > 0):
        raise ModelError(f"solve_profile: alpha and dtau must be > 0 (got {alpha}, {dtau})")
    sign_change = np.nonzero(np.diff(np.sign(tau)) != 0)[0]
    roots = [y[i] - tau[i] * (y[i + 1] - y[i]) / (tau[i + 1] - tau[i]) for i in sign_change]
    knots = sorted(set([y[0]] + [r for r in roots if y[0] < r < y[-1]] + [y[-1]]))
    width = y[-1] - y[0]
    # Uniform Simpson grid on each piece between zeros of tau (the kink of sgn(tau)).
    grids, us = [], []
    u_start, total = 0.0, 0.0
    for k0, k1 in zip(knots[:-1], knots[1:]):
        n = max(5, int(n_fine * (k1 - k0) / width) | 1)
        g = np.linspace(k0, k1, n)
        t = np.interp(g, y, tau)
        ts = np.interp(g, y, tau_s)
        mid_sign = np.sign(np.interp(0.5 * (k0 + k1), y, tau))
        barrier = np.maximum(ts - np.abs(t), 0.0)
        dudy = -mid_sign * alpha * np.exp(-barrier / dtau)
        seg = u_start + integrate.cumulative_simpson(dudy, x=g, initial=0.0)
        total += integrate.simpson(seg, x=g)
        grids.append(g)
        us.append(seg)
        u_start = seg[-1]
    grid = np.concatenate(grids)
    u = np.concatenate(us) - total / width + 1.0
    return np.interp(y, grid, u)


def lower_wall_velocity(half_width, tilt_deg, alpha, dtau, phi_deg):
    return float(velocity_profile(np.array([-half_width]), half_width, tilt_deg, alpha, dtau,
                                  phi_deg)[0])


def validity_limit_deg(half_width, alpha=paper.ALPHA, dtau=paper.DTAU, phi_deg=paper.PHI_DEG):
    """Smallest tilt at which the model predicts u < 0 at the lower wall (NaN if none)."""
    limit = 90.0 - phi_deg
    f = lambda th: lower_wall_velocity(half_width, th, alpha, dtau, phi_deg)  # noqa: E731
    if f(0.0) < 0:
        return 0.0
    if f(limit) >= 0:
        return math.nan
    return float(optimize.brentq(f, 0.0, limit, xtol=1e-10))


def binned_profile(y_centres, bin_width, half_width, tilt_deg, alpha, dtau, phi_deg, sub=9):
    """The model averaged over each bin, as the DEM's u(y) is (binned displacements)."""
    yc = np.asarray(y_centres, float)
    off = (np.arange(sub) + 0.5) / sub - 0.5
    pts = np.clip(yc[:, None] + bin_width * off[None, :], -half_width, half_width)
    return velocity_profile(pts, half_width, tilt_deg, alpha, dtau, phi_deg).mean(axis=1)


def fit_alpha_dtau(profiles, phi_deg=paper.PHI_DEG, x0=(0.5, 1.0), bounds=((1e-4, 20.0), (1e-3, 50.0))):
    """Least-squares fit of (alpha, dtau) to one or more measured profiles.

    `profiles`: list of dicts with y, u, u_se, half_width, tilt_deg (and optionally
    dtau_scale: the profile's dtau is the fitted dtau times it, e.g. its mean stress for a
    dtau proportional to the stress).  Residuals are weighted by the standard errors; the
    fit runs from several starting points and raises if none converges (never a silent
    default).
    """
    ys = [(np.asarray(p["y"]), np.asarray(p["u"]), np.asarray(p["u_se"]), p) for p in profiles]

    def resid(theta):
        a, dtau = np.exp(theta)
        out = []
        for y, u, se, p in ys:
            ok = np.isfinite(u) & np.isfinite(se)
            um = binned_profile(y[ok], p.get("bin_width", 1.0), p["half_width"], p["tilt_deg"],
                                a, dtau * p.get("dtau_scale", 1.0), phi_deg)
            out.append((um - u[ok]) / np.maximum(se[ok], lsq.SE_FLOOR))
        return np.concatenate(out)

    lo = np.log([bounds[0][0], bounds[1][0]])
    hi = np.log([bounds[0][1], bounds[1][1]])
    starts = [x0, (0.1, 0.3), (2.0, 3.0), (0.3, 5.0), (5.0, 0.2)]
    best = lsq.multistart(resid, [np.log(s) for s in starts], lo, hi, skip=ModelError)
    if best is None:
        raise ModelError("fit_alpha_dtau: no start converged")
    a, dtau = np.exp(best.x)
    J = best.jac
    dof = max(1, len(best.fun) - 2)
    try:
        cov_log = np.linalg.inv(J.T @ J) * (2 * best.cost / dof)
        se = np.sqrt(np.diag(cov_log)) * np.array([a, dtau])
    except np.linalg.LinAlgError:
        se = np.array([np.nan, np.nan])
    at_bound = lsq.at_bound(best.x, lo, hi)
    return {"alpha": float(a), "dtau": float(dtau), "alpha_se": float(se[0]),
            "dtau_se": float(se[1]), "chi2_per_dof": float(2 * best.cost / dof),
            "at_bound": at_bound, "n_points": int(len(best.fun))}


# --- the model stage's datasets (reading and writing: chuteflow.stages.model) ----------
def calibration_phi(cal, p: dict) -> float:
    """phi of eq. 8: the calibration scene's measured wall friction angle, or model.phi_deg."""
    return (float(cal["wall_friction_angle_deg"]) if p["phi_source"] == "measured"
            else float(p["phi_deg"]))


def check_calibration(cal, name: str) -> None:
    """Refuse to calibrate on a profile that failed the flux condition eq. 1."""
    if not int(cal["flux_check"]):
        raise ModelError(f"{name}: the calibration profile is flagged unsteady "
                         f"(flux {float(cal['flux']):.3f}); refusing to calibrate the model on it")


def parameters_dataset(cal, sources: list, p: dict, calibration: str = "") -> xr.Dataset:
    """alpha, dtau of eq. 4 fitted to the usable profiles of `sources` (the calibration
    profile `cal` alone unless model.global_fit), with phi and the validity limit at the
    calibration width (results/model/params.nc)."""
    phi = calibration_phi(cal, p)
    res = fit_alpha_dtau([profile_dict(d) for d in sources if usable(d)], phi_deg=phi)
    b = float(cal.attrs["half_width"])
    limit = validity_limit_deg(b, res["alpha"], res["dtau"], phi)
    return xr.Dataset({
        "alpha": scalar(res["alpha"], "1", "alpha of eq. 4 (velocity gradient at the wall)"),
        "alpha_se": scalar(res["alpha_se"], "1", "standard error of alpha"),
        "dtau": scalar(res["dtau"], "rho g d", "stress fluctuation dtau of eq. 4"),
        "dtau_se": scalar(res["dtau_se"], "rho g d", "standard error of dtau"),
        "phi_deg": scalar(phi, "degree", "internal friction angle used in eq. 8"),
        "chi2_per_dof": scalar(res["chi2_per_dof"], "1", "reduced chi-square of the fit"),
        "validity_limit_deg": scalar(limit, "degree",
                                     "smallest tilt with u < 0 at the lower wall (at the "
                                     "calibration width)"),
        "at_bound": scalar(int(res["at_bound"]), "flag", "1: a parameter sits on its bound"),
    }, attrs={"title": "stress-fluctuation model parameters (eq. 4)",
              "calibration": calibration, "global_fit": int(p["global_fit"]),
              "calibration_half_width": b})


def mean_stress(ds, wall_exclusion: float = 1.0) -> float:
    """Mean sigma_y away from the walls (rho g d): the stress level of a scene."""
    core = np.abs(ds["y"].values) <= float(ds.attrs["half_width"]) - wall_exclusion
    return float(np.mean(ds["sigma_y"].values[core]))


def dtau_laws(profiles: list[dict], phi_deg: float) -> dict:
    """Test the paper's assumption that dtau does not depend on the mean stress.

    `profiles`: profile dicts with `sigma_mean` (mean_stress).  Returns alpha and dtau
    fitted to every profile alone (with errors), and two global fits with the same two
    parameters: dtau constant (the paper) and dtau = kappa sigma_mean (fluctuations scale
    with the stress), each with its chi-square and the beta it predicts per profile
    (closed forms fitted our way)."""
    from ..fit import fits

    per = [fit_alpha_dtau([p], phi_deg) for p in profiles]
    const = fit_alpha_dtau(profiles, phi_deg)
    prop = fit_alpha_dtau([{**p, "dtau_scale": p["sigma_mean"]} for p in profiles], phi_deg)

    def beta_of(alpha, dtau, p):
        try:
            u = binned_profile(p["y"], p.get("bin_width", 1.0), p["half_width"], p["tilt_deg"],
                               alpha, dtau, phi_deg)
            return fits.fit_shear_zone(p["y"], u, p["half_width"], None,
                                       p["tilt_deg"] == 0)["beta"]
        except (ModelError, fits.FitError):
            return math.nan

    return {
        "alpha": [r["alpha"] for r in per], "alpha_se": [r["alpha_se"] for r in per],
        "dtau": [r["dtau"] for r in per], "dtau_se": [r["dtau_se"] for r in per],
        "const": const, "prop": prop,
        "beta_const": [beta_of(const["alpha"], const["dtau"], p) for p in profiles],
        "beta_prop": [beta_of(prop["alpha"], prop["dtau"] * p["sigma_mean"], p)
                      for p in profiles],
    }


# The paper's own parameters (section V, fitted at 2b = 16; phi from the tilted bins): every
# verdict on the model states this baseline beside ours.
PAPER_PARAMETERS = paper.PARAMETERS


def negative_barrier_fraction(tau, tau_s) -> float:
    """Fraction of the section where |tau| exceeds tau_s: eq. 4's barrier is negative
    there and is clipped to zero (the layer flows at its fastest), so it is reported."""
    tau, tau_s = np.asarray(tau, float), np.asarray(tau_s, float)
    ok = np.isfinite(tau) & np.isfinite(tau_s)
    return float(np.mean(tau_s[ok] - np.abs(tau[ok]) < 0)) if ok.any() else math.nan


def predict_scene(d, alpha: float, dtau: float, phi: float, log) -> dict:
    """Eq. 4 against one measured profile: closed forms with our parameters and with the
    paper's, eq. 4 with the DEM's own stresses, their rms errors, beta of each fitted our
    way (plug-parabola), the validity limit and the clipped (negative) barrier."""
    from ..fit import fits

    pr = profile_dict(d)
    b, tilt, y = pr["half_width"], pr["tilt_deg"], pr["y"]
    ok = np.isfinite(pr["u"])
    out = {"y": y, "u": pr["u"], "u_se": pr["u_se"]}
    for tag, (a_, dt_, ph_) in (("", (alpha, dtau, phi)),
                                ("_paper", tuple(PAPER_PARAMETERS.values()))):
        try:
            u = binned_profile(y, pr["bin_width"], b, tilt, a_, dt_, ph_)
        except ModelError as exc:
            print(f"[model] {d.attrs.get('title', '')}: {exc}", file=log)
            u = np.full(len(y), np.nan)
        out["u_model" + tag] = u
        out["rms" + tag] = float(np.sqrt(np.nanmean((u - pr["u"])[ok] ** 2)))
        out["limit" + tag] = validity_limit_deg(b, a_, dt_, ph_)
        try:
            out["beta" + tag] = fits.fit_shear_zone(y, u, b, None, tilt == 0)["beta"]
        except fits.FitError:
            out["beta" + tag] = math.nan
    # Eq. 4 integrated with the DEM's own measured stresses: tau(y) and
    # tau_s(y) = tan(phi) sigma_y(y) (Coulomb on vertical planes, section IV).
    yg, tau_m = d["y"].values, d["tau"].values
    taus_m = math.tan(math.radians(phi)) * d["sigma_y"].values
    out["u_measured"] = np.interp(y, yg, solve_profile(yg, tau_m, taus_m, alpha, dtau))
    out["rms_measured"] = float(np.sqrt(np.nanmean((out["u_measured"] - pr["u"])[ok] ** 2)))
    out["negative_barrier"] = negative_barrier_fraction(tau_m, taus_m)
    out["beyond"] = int(np.isfinite(out["limit"]) and tilt >= out["limit"])
    return out


def _padded(res: list[dict], key: str) -> np.ndarray:
    """Per-scene profiles `key` in one table, padded to the widest bin with NaN."""
    out = np.full((len(res), max(len(r["y"]) for r in res)), np.nan)
    for i, r in enumerate(res):
        out[i, :len(r[key])] = r[key]
    return out


def predictions_dataset(profs: list, labels: list[str], res: list[dict], alpha: float,
                        dtau: float, phi: float) -> xr.Dataset:
    """Every scene's predict_scene result `res` (profiles `profs`, scene names `labels`)
    in one dataset (results/model/predictions.nc)."""
    nmax = max(len(r["y"]) for r in res)
    sk = ("scene", "k")

    def col(key):
        return np.array([r[key] for r in res], float)

    return xr.Dataset({
        "y_bin": var(_padded(res, "y"), sk, "d", "bin centre across the channel"),
        "u_dem": var(_padded(res, "u"), sk, "1", "DEM velocity profile (relative displacement)"),
        "u_dem_se": var(_padded(res, "u_se"), sk, "1", "standard error of the DEM profile"),
        "u_model": var(_padded(res, "u_model"), sk, "1", "model prediction, closed forms eq. 6/9"),
        "u_model_paper": var(_padded(res, "u_model_paper"), sk, "1",
                             "closed forms eq. 6/9 with the paper's alpha, dtau, phi"),
        "u_model_measured_stress": var(_padded(res, "u_measured"), sk, "1",
                                       "model prediction, eq. 4 with the DEM's measured stresses"),
        "rms_error": var(col("rms"), ("scene",), "1", "rms error of the closed-form prediction"),
        "rms_error_paper": var(col("rms_paper"), ("scene",), "1",
                               "rms error of the closed forms with the paper's parameters"),
        "rms_error_measured_stress": var(col("rms_measured"), ("scene",), "1",
                                         "rms error with the DEM's measured stresses"),
        "beta_model": var(col("beta"), ("scene",), "d",
                          "beta of the closed-form prediction, plug-parabola fit"),
        "beta_model_paper": var(col("beta_paper"), ("scene",), "d",
                                "beta of the paper-parameter prediction, plug-parabola fit"),
        "validity_limit_deg": var(col("limit"), ("scene",), "degree",
                                  "smallest tilt with predicted u < 0 at the lower wall"),
        "validity_limit_paper_deg": var(col("limit_paper"), ("scene",), "degree",
                                        "the same with the paper's alpha, dtau, phi"),
        "beyond_validity": var(col("beyond").astype(int), ("scene",), "flag",
                               "1: the tilt is beyond the validity limit"),
        "negative_barrier_fraction": var(col("negative_barrier"), ("scene",), "1",
                                         "fraction of the section with |tau| > tan(phi) "
                                         "sigma_y (barrier clipped to 0)"),
        "width": var([float(d.attrs["width"]) for d in profs], ("scene",), "d", "bin width 2b"),
        "tilt_deg": var([float(d.attrs["tilt_deg"]) for d in profs], ("scene",), "degree", "tilt"),
        "u_model_lower_wall": var(_padded(res, "u_model")[:, 0], ("scene",), "1",
                                  "predicted u in the bin at y = -b"),
        "profile_steady": var([int(d["flux_check"]) for d in profs], ("scene",), "flag",
                              "1: the DEM profile passed the flux check"),
    }, coords={"scene": var(labels, ("scene",), "1", "scene group"),
               "k": var(np.arange(nmax), ("k",), "1", "bin index from the lower wall")},
       attrs={"title": "stress-fluctuation model predictions", "alpha": alpha, "dtau": dtau,
              "phi_deg": phi, **{f"paper_{k}": v for k, v in PAPER_PARAMETERS.items()}})


def dtau_phi(profs: list, p: dict) -> float:
    """One phi for every scene of the dtau laws, as in the calibration: the mean of the
    scenes' measured wall friction angles, or model.phi_deg."""
    return float(np.mean([float(d["wall_friction_angle_deg"]) if p["phi_source"] == "measured"
                          else float(p["phi_deg"]) for d in profs]))


def dtau_laws_dataset(names: list[str], profs: list, p: dict) -> xr.Dataset:
    """dtau per scene and the two global laws (dtau_laws) of the usable profiles `profs`
    (scene names `names`): results/model/dtau_laws.nc."""
    phi = dtau_phi(profs, p)
    dicts = [{**profile_dict(d), "sigma_mean": mean_stress(d)} for d in profs]
    r = dtau_laws(dicts, phi)
    sc = ("scene",)
    return xr.Dataset({
        "width": var([float(d.attrs["width"]) for d in profs], sc, "d", "bin width 2b"),
        "tilt_deg": var([float(d.attrs["tilt_deg"]) for d in profs], sc, "degree", "tilt"),
        "sigma_mean": var([x["sigma_mean"] for x in dicts], sc, "rho g d",
                          "mean sigma_y away from the walls"),
        "alpha": var(r["alpha"], sc, "1", "alpha fitted to this scene alone"),
        "alpha_se": var(r["alpha_se"], sc, "1", "standard error of alpha"),
        "dtau": var(r["dtau"], sc, "rho g d", "dtau fitted to this scene alone"),
        "dtau_se": var(r["dtau_se"], sc, "rho g d", "standard error of dtau"),
        "beta_const": var(r["beta_const"], sc, "d", "beta predicted with one alpha, one dtau"),
        "beta_prop": var(r["beta_prop"], sc, "d",
                         "beta predicted with one alpha and dtau = kappa sigma_mean"),
        "const_alpha": scalar(r["const"]["alpha"], "1", "alpha, dtau constant"),
        "const_dtau": scalar(r["const"]["dtau"], "rho g d", "dtau, constant law"),
        "const_chi2_per_dof": scalar(r["const"]["chi2_per_dof"], "1", "chi2/dof, constant law"),
        "prop_alpha": scalar(r["prop"]["alpha"], "1", "alpha, proportional law"),
        "prop_kappa": scalar(r["prop"]["dtau"], "1", "kappa of dtau = kappa sigma_mean"),
        "prop_chi2_per_dof": scalar(r["prop"]["chi2_per_dof"], "1",
                                    "chi2/dof, proportional law"),
    }, coords={"scene": var(names, sc, "1", "scene group")},
       attrs={"title": "dtau against the mean stress (is dtau independent of 2b?)",
              "phi_deg": phi})
