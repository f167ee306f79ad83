"""Claims table: the paper's statements against our results (results/summary.csv).

Inputs (netCDF only): beta_vs_width (fits), params and predictions (model), every
profile and fit, and the NGF predictions.  Output: one CSV row per claim with the
paper's value, ours, our uncertainty and a verdict.  Each claim is a small function
returning a `Claim` (or None where the scenes it needs were not simulated); the paper's
values and our tolerances are declared once, in PAPER.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass

import numpy as np

from . import lsq
from . import paper as the_paper
from .io import atomic_path, open_dataset

# The paper's values (section / figure) and the tolerance within which we call ours
# "agrees" (relative, unless noted); a verdict also agrees within 2 standard errors.
PAPER = {
    "beta": (the_paper.BETA, 0.2),                    # shear-zone thickness (experiment, Fig. 6)
    "alpha": (the_paper.ALPHA, 0.2),                  # eq. 4, fitted at 2b = 16
    "dtau": (the_paper.DTAU, 0.2),                    # eq. 4, rho g d
    "slip_free": (the_paper.SLIP_FREE, 0.15),         # wall slip velocity, MD in a 15 d bin
    "slip_blocked": (the_paper.SLIP_BLOCKED, 0.15),   # the same with rotation blocked
    "concentration_layer": (the_paper.CONCENTRATION_LAYER, 0.3),
    "wall_friction_deg": (the_paper.WALL_FRICTION_DEG, 0.1),
    "validity_deg": (the_paper.VALIDITY_DEG, None),   # model predicts u < 0 at the lower wall above
    "flow_limit_deg": (the_paper.FLOW_LIMIT_DEG, None),  # 90 deg - delta, delta = 21 deg
}
MOMENTUM_TOL = 0.03       # |d tau/dy / cos theta - 1| we accept as free of end effects
ASYMMETRY_SLACK = 0.5     # d: a smaller dip between consecutive tilts still counts as growth


@dataclass(frozen=True)
class Claim:
    claim: str
    paper: str
    ours: float
    uncertainty: float
    verdict: str


def verdict(ours: float, se: float, key: str, n_seeds: int | None = None) -> str:
    """Against PAPER[key]: 'agrees' when ours +- 2 se lies within the claim's tolerance
    (or 2 se) of the paper's value, 'differs' when it lies wholly outside, else
    'undecided at n seeds' with the seeds that would decide it (the interval shrinking as
    1/sqrt(n) until it clears the tolerance's edge)."""
    paper, tol_rel = PAPER[key]
    if not np.isfinite(ours):
        return "not measured"
    diff = ours - paper
    tol = (tol_rel or 0.0) * abs(paper)
    se = se if np.isfinite(se) else 0.0
    if abs(diff) + 2 * se <= max(tol, 2 * se) and (tol > 0 or abs(diff) <= 2 * se):
        return f"agrees ({diff:+.2g})"
    if abs(diff) - 2 * se > tol:
        return f"differs by {diff:+.2g} ({100 * diff / paper:+.0f}%)"
    return undecided(diff, se, tol, n_seeds)


def undecided(diff: float, se: float, tol: float, n_seeds: int | None) -> str:
    edge = abs(abs(diff) - tol)
    at = f" at {n_seeds} seeds" if n_seeds else ""
    if n_seeds and edge > 0 and se > 0:
        need = int(math.ceil(n_seeds * (2 * se / edge) ** 2))
        return f"undecided{at} ({diff:+.2g}; ≈ {need} seeds would decide)"
    return f"undecided{at} ({diff:+.2g})"


def split_verdict(f, q: str, key: str, transform=None) -> str:
    """The verdict on the fit's two seed halves (first and second half of its seeds, each
    with the standard error of its per-seed values, or the whole's scaled by sqrt(n/n_half)),
    and on the whole: a verdict the halves do not share is undecided."""
    n = int(f.attrs.get("n_seeds", 1))
    err = float(f[q + "_err"]) if q + "_err" in f else float(f[q + "_se"])
    whole = float(f[q]) if transform is None else transform(f)
    v = verdict(whole, err, key, n)
    per = f[q + "_per_seed"].values if q + "_per_seed" in f else None
    if per is None or n < 2 or v.startswith("undecided"):
        return v
    halves = [per[: n // 2], per[n // 2:]]
    word = []
    for h in halves:
        se_h = (float(np.std(h, ddof=1) / math.sqrt(len(h))) if len(h) >= 3
                else err * math.sqrt(n / len(h)))
        word.append(verdict(float(np.mean(h)), se_h, key, len(h)).split()[0])
    if len(set(word)) > 1 or word[0] != v.split()[0]:
        # the halves disagree although the whole may look decided: the margin is not yet
        # clear of the seed-to-seed scatter; twice the seeds is the honest estimate
        paper, _ = PAPER[key]
        return (f"undecided at {n} seeds ({whole - paper:+.2g}; the seed halves read "
                f"{word[0]} / {word[1]}; ≈ {2 * n} seeds would decide)")
    return v + "; both seed halves agree"


def width_slope(width, value, se):
    """Weighted least-squares slope of value against width with its standard error
    (weights 1/se^2; the error is scaled by sqrt(chi2/dof) when the points scatter more
    than their errors, never below the errors alone)."""
    width, value = np.asarray(width, float), np.asarray(value, float)
    se = np.maximum(np.asarray(se, float), lsq.SE_FLOOR)
    A = np.vstack([width, np.ones_like(width)]).T / se[:, None]
    coef, *_ = np.linalg.lstsq(A, value / se, rcond=None)
    cov = np.linalg.inv(A.T @ A)
    dof = len(width) - 2
    chi2 = float(np.sum(((A @ coef) - value / se) ** 2))
    inflate = max(1.0, chi2 / dof) if dof > 0 else 1.0
    return float(coef[0]), float(math.sqrt(cov[0, 0] * inflate))


def label(ds) -> str:
    t = float(ds.attrs["tilt_deg"])
    return (f"2b = {ds.attrs['width']:g}" if t == 0 else f"θ = {t:g}°") + (
        " (rot. blocked)" if ds.attrs.get("variant") == "blocked" else "")


def _key(ds) -> tuple:
    return (float(ds.attrs["width"]), float(ds.attrs["tilt_deg"]), ds.attrs["variant"])


def _valid(f) -> bool:
    return bool(int(f["profile_steady"]))


# --- beta against the width ---------------------------------------------------------
def beta_mean(beta) -> Claim:
    w, b, se = beta["width"].values, beta["beta"].values, beta["beta_se"].values
    unmerged = (beta["merged"].values == 0) & (beta["steady"].values == 1)
    bm = float(np.mean(b[unmerged])) if unmerged.any() else math.nan
    bm_se = float(np.sqrt(np.nansum(se[unmerged] ** 2)) / max(unmerged.sum(), 1))
    return Claim("shear-zone thickness beta (d), mean over unmerged widths", "≈ 5", bm, bm_se,
                 "no verdict on a mean: see the slope rows" if len(w) >= 2
                 else verdict(bm, bm_se, "beta"))


def _trend_word(span: float, span_se: float) -> str:
    return "agrees" if abs(span) <= 2 * span_se else "differs"


def width_trend(beta, key: str, what: str, fitsd: list | None = None) -> Claim | None:
    """Change of `key` across the widths from a weighted linear fit, with its error (the
    reported errors, which cover another realisation); the same on the two seed halves of
    the vertical fits, and undecided where the halves disagree."""
    w = beta["width"].values
    if len(w) < 2 or key not in beta:
        return None
    err = beta[f"{key}_err"].values if f"{key}_err" in beta else beta[f"{key}_se"].values
    slope, slope_se = width_slope(w, beta[key].values, err)
    scale = w.max() - w.min()
    span, span_se = slope * scale, slope_se * scale
    word = _trend_word(span, span_se)
    values = ", ".join(f"{x:g}: {v:.2f}" for x, v in zip(w, beta[key].values))
    text = ("agrees (width-independent)" if word == "agrees"
            else f"differs: grows by {span:+.1f} ± {span_se:.1f} d ({values})")
    halves = _trend_halves(key, w, fitsd) if fitsd else None
    if halves is not None:
        words = [_trend_word(*h) for h in halves]
        detail = "; halves: " + " / ".join(f"{a:+.1f} ± {b:.1f}" for a, b in halves)
        text = (text + "; both seed halves agree" + detail if set(words) == {word}
                else f"undecided ({span:+.1f} ± {span_se:.1f} d){detail}")
    return Claim(f"change of {what} from 2b = {w.min():g} to {w.max():g} (d; weighted "
                 "linear fit)", "≈ 0 (independent of 2b)", span, span_se, text)


def _trend_halves(key: str, widths, fitsd: list):
    """(span, span_se) of each seed half from the vertical free fits' per-seed values."""
    vert = {float(f.attrs["width"]): f for f in fitsd
            if float(f.attrs["tilt_deg"]) == 0 and f.attrs["variant"] == "free"
            and f"{key}_per_seed" in f}
    if not all(float(x) in vert for x in widths):
        return None
    out = []
    for half in (0, 1):
        vals, ses = [], []
        for x in widths:
            per = vert[float(x)][f"{key}_per_seed"].values
            n = len(per)
            if n < 2:
                return None
            h = per[: n // 2] if half == 0 else per[n // 2:]
            err = float(vert[float(x)][f"{key}_err"])
            vals.append(float(np.mean(h)))
            ses.append(float(np.std(h, ddof=1) / math.sqrt(len(h))) if len(h) >= 3
                       else err * math.sqrt(n / len(h)))
        slope, slope_se = width_slope(widths, vals, ses)
        scale = max(widths) - min(widths)
        out.append((slope * scale, slope_se * scale))
    return out


# --- the model's parameters and predictions -------------------------------------------
def model_parameter(par, name: str, what: str) -> Claim:
    value, se = float(par[name]), float(par[f"{name}_se"])
    return Claim(what, f"{PAPER[name][0]:g}", value, se, verdict(value, se, name))


def validity_limit(par, pred=None) -> Claim:
    lim = float(par["validity_limit_deg"])
    baseline = ""
    if pred is not None and "validity_limit_paper_deg" in pred:
        b = float(par.attrs.get("calibration_half_width", math.nan))
        at = np.nonzero(np.isclose(pred["width"].values, 2 * b))[0]
        if len(at):
            baseline = (f"; {float(pred['validity_limit_paper_deg'].values[at[0]]):.1f} with "
                        f"the paper's alpha = {the_paper.ALPHA:g}, dtau = {the_paper.DTAU:g}, phi = "
                        f"{the_paper.PHI_DEG:g} (the baseline)")
    return Claim("tilt above which the model predicts u < 0 at the lower wall (deg)",
                 f"above ≈ {PAPER['validity_deg'][0]:g}", lim, math.nan,
                 f"{lim:.1f} with our alpha, dtau, phi = {float(par['phi_deg']):.1f}{baseline}")


def flow_limit() -> Claim:
    return Claim("flow limit theta < 90 - delta (deg)", f"{PAPER['flow_limit_deg'][0]:g}",
                 math.nan, math.nan,
                 "not measured: tilts at or beyond the limit are refused by the config check")


def model_rms(pred) -> Claim:
    err = pred["rms_error"].values
    worst = str(pred["scene"].values[int(np.nanargmax(err))])
    base = (f"; with the paper's parameters {float(np.nanmean(pred['rms_error_paper'])):.3f}"
            if "rms_error_paper" in pred else "")
    return Claim("model rms prediction error, all scenes", "'good agreement'",
                 float(np.nanmean(err)), float(np.nanstd(err)),
                 f"max {float(np.nanmax(err)):.3f} at {worst}{base}")


def model_beta(pred) -> Claim | None:
    """beta of the model's own profiles fitted our way, ours and the paper's parameters,
    against the DEM's: the model's width dependence, not a mean over widths."""
    if "beta_model_paper" not in pred:
        return None
    vert = np.nonzero((pred["tilt_deg"].values == 0)
                      & np.array([not str(n).endswith("blocked") for n in pred["scene"].values]))[0]
    if not len(vert):
        return None
    vert = vert[np.argsort(pred["width"].values[vert])]
    w = pred["width"].values[vert]
    ours, paper = pred["beta_model"].values[vert], pred["beta_model_paper"].values[vert]
    return Claim("beta of eq. 6 itself, fitted our way (d), by width", "≈ 5 (experiment)",
                 float(ours[-1] - ours[0]), math.nan,
                 "our alpha, dtau: " + ", ".join(f"{x:g}: {v:.2f}" for x, v in zip(w, ours))
                 + "; paper's: " + ", ".join(f"{x:g}: {v:.2f}" for x, v in zip(w, paper))
                 + " (ours = change across the widths)")


def ngf_comparison(ng) -> list[Claim]:
    t = ng["tilt_deg"].values
    free = np.array([not str(n).endswith("blocked") and str(n) != ng.attrs["calibration"]
                     for n in ng["scene"].values])  # predictions only: not the calibration
    out = []
    for what, sel in (("width independence (vertical bins)", (t == 0) & free),
                      ("tilt asymmetry (tilted bins)", (t > 0) & free)):
        if not sel.any():
            continue
        e = float(np.nanmean(ng["rms_error_eyring"].values[sel]))
        n_ = float(np.nanmean(ng["rms_error_ngf"].values[sel]))
        better = "NGF" if n_ < e else "Eyring"
        out.append(Claim(f"which theory predicts the {what} better: mean rms error",
                         "(not in the paper)", n_, math.nan,
                         f"smaller rms: {better}, by {abs(e - n_):.3f} (Eyring {e:.3f} with 2 "
                         f"parameters, NGF {n_:.3f} with 3; no error estimate, so not a "
                         "verdict: two realisations have ranked them differently)"))
    return out


def profile_asymmetry(y, u, half_width) -> tuple[float, float]:
    """beta_lower - beta_upper (per-wall plug-parabola fit) and u(-b)/u(+b) (outer bins)."""
    from .fits import FitError, fit_shear_zone

    ok = np.isfinite(y) & np.isfinite(u)
    y, u = np.asarray(y)[ok], np.asarray(u)[ok]
    try:
        r = fit_shear_zone(y, u, half_width, symmetric=False)
    except FitError:
        return math.nan, math.nan
    return r["beta_lower"] - r["beta_upper"], float(u[0] / u[-1]) if u[-1] != 0 else math.nan


def theory_asymmetry(pred, ng) -> Claim | None:
    """Judge eq. 4 and NGF on the tilt asymmetry itself (not on rms): per tilt, the layer
    asymmetry and the wall-velocity ratio of the DEM against each theory."""
    names = [str(n) for n in ng["scene"].values]
    rows, err = [], {"Eyring": [], "NGF": []}
    for i, name in enumerate(str(n) for n in pred["scene"].values):
        t = float(pred["tilt_deg"].values[i])
        if t <= 0 or name not in names:
            continue
        y = pred["y_bin"].values[i]
        b = float(pred["width"].values[i]) / 2
        dem_a, dem_r = profile_asymmetry(y, pred["u_dem"].values[i], b)
        eyr_a, eyr_r = profile_asymmetry(y, pred["u_model"].values[i], b)
        ngf_a, ngf_r = profile_asymmetry(y, ng["u_ngf"].values[names.index(name)], b)
        err["Eyring"].append(abs(eyr_a - dem_a))
        err["NGF"].append(abs(ngf_a - dem_a))
        rows.append(f"{t:g}°: DEM {dem_a:+.1f} d, u-/u+ {dem_r:.2f}; eq. 4 {eyr_a:+.1f}, "
                    f"{eyr_r:.2f}; NGF {ngf_a:+.1f}, {ngf_r:.2f}")
    if not rows:
        return None
    e, n_ = float(np.nanmean(err["Eyring"])), float(np.nanmean(err["NGF"]))
    better = "NGF" if n_ < e else "eq. 4"
    return Claim("which theory follows the tilt asymmetry beta_lower - beta_upper: mean "
                 "|theory - DEM| (d)", "(not in the paper)", min(e, n_), math.nan,
                 f"{better} (eq. 4 {e:.2f} d, NGF {n_:.2f} d): " + "; ".join(rows))


# --- wall slip, rotation, walls, concentration ------------------------------------------
def reference_width(profs) -> float:
    """The vertical free bin closest to the paper's 15 d MD bin."""
    return min((_key(d) for d in profs),
               key=lambda k: (k[1] != 0, k[2] != "free", abs(k[0] - 15)))[0]


def wall_slip(fby: dict, width: float, variant: str) -> Claim:
    key = "slip_free" if variant == "free" else "slip_blocked"
    paper = PAPER[key][0]
    f = fby.get((width, 0.0, variant))
    if f is None:
        return Claim(f"wall slip velocity, {variant} rotation", f"≈ {paper}", math.nan,
                     math.nan, "not simulated")
    uw = 0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"]))
    se = (float(f["u_wall_err"]) if "u_wall_err" in f
          else 0.5 * math.hypot(float(f["u_wall_lower_se"]), float(f["u_wall_upper_se"])))
    vd = (split_verdict(f, "u_wall", key, lambda g: uw) if "u_wall_per_seed" in f
          else verdict(uw, se, key))
    return Claim(f"wall slip velocity at 2b = {width:g}, {variant} rotation",
                 f"≈ {paper} (MD, 15 d bin)", uw, se,
                 vd if _valid(f) else "unsteady profile: not a valid measurement")


def beta_blocked(fby: dict, width: float) -> Claim | None:
    fb = fby.get((width, 0.0, "blocked"))
    if fb is None:
        return None
    b = float(fb["beta"])
    se = float(fb["beta_err"]) if "beta_err" in fb else float(fb["beta_se"])
    vd = split_verdict(fb, "beta", "beta") if "beta_per_seed" in fb else verdict(b, se, "beta")
    return Claim(f"beta with rotation blocked, 2b = {width:g} (d)", "≈ 5", b, se,
                 vd if _valid(fb) else "unsteady profile: not a valid measurement")


def concentration_layer(d) -> float:
    """Distance from the wall over which C stays below 95% of the way from its wall
    minimum to the central plateau (mean over |y| < b/4), averaged over both walls."""
    y, c = d["y"].values, d["C"].values
    b = float(d.attrs["half_width"])
    plateau = float(np.mean(c[np.abs(y) <= b / 4]))
    out = []
    for side in (-1, 1):
        sel = (side * y) >= 0
        ys, cs = np.abs(y[sel]), c[sel]
        order = np.argsort(-ys)   # from the wall inwards
        ys, cs = ys[order], cs[order]
        cmin = float(cs[ys >= b - 1.5].min())
        target = cmin + 0.95 * (plateau - cmin)
        above = np.nonzero((cs >= target) & (ys < b - 0.5))[0]
        out.append(b - float(ys[above[0]]) if len(above) else math.nan)
    return float(np.nanmean(out))


def concentration(by: dict) -> Claim:
    widest = max((k for k in by if k[1] == 0 and k[2] == "free"), key=lambda k: k[0])
    thick = concentration_layer(by[widest])
    return Claim(f"concentration boundary layer at 2b = {widest[0]:g} (d)", "≈ 10", thick,
                 math.nan, verdict(thick, math.nan, "concentration_layer"))


def wall_friction(profs) -> Claim:
    mu = [float(p["wall_friction_angle_deg"]) for p in profs
          if float(p.attrs["tilt_deg"]) == 0 and p.attrs["variant"] == "free"]
    return Claim("effective wall friction angle (deg), vertical bins, free rotation", "18 (MD)",
                 float(np.mean(mu)), float(np.std(mu) / math.sqrt(max(len(mu), 1))),
                 verdict(float(np.mean(mu)), float(np.std(mu)), "wall_friction_deg"))


def asymmetry(fby: dict, width: float) -> Claim | None:
    tilts = sorted((k for k in fby if k[0] == width and k[2] == "free"), key=lambda k: k[1])
    if len(tilts) < 2:
        return None
    asym = [float(fby[k]["beta_lower"]) - float(fby[k]["beta_upper"]) for k in tilts]
    grows = (all(b2 >= b1 - ASYMMETRY_SLACK for b1, b2 in zip(asym, asym[1:]))
             and asym[-1] > asym[0])
    return Claim("asymmetry beta_lower - beta_upper (d) at the largest tilt", "grows with tilt",
                 asym[-1], math.nan, ("agrees: " if grows else "differs: ")
                 + ", ".join(f"{k[1]:g}°: {a:+.1f}" for k, a in zip(tilts, asym)))


# --- checks of our own runs -------------------------------------------------------------
def momentum_vertical(profs) -> Claim:
    vert = sorted((p for p in profs if float(p.attrs["tilt_deg"]) == 0),
                  key=lambda q: (q.attrs["width"], q.attrs["variant"]))
    worst = max(vert, key=lambda p: abs(float(p["momentum_balance"])))
    err = abs(float(worst["momentum_balance"]))
    return Claim("momentum balance in the vertical bins: max |d tau/dy / cos theta - 1|",
                 "0 (eq. 2)", err, float(worst["momentum_balance_se"]),
                 (f"within {MOMENTUM_TOL:.0%}: " if err <= MOMENTUM_TOL
                  else f"exceeds {MOMENTUM_TOL:.0%} (worst {label(worst)}): ") + ", ".join(
                     f"2b={float(p.attrs['width']):g}: {float(p['momentum_balance']):+.3f}"
                     f"±{float(p['momentum_balance_se']):.3f}" for p in vert))


def band_budget(profs) -> Claim | None:
    """The band's force budget in the vertical bins, from its contacts: the share of its
    weight the walls carry (1: uniform band), the cut that carries the rest, the closure."""
    vert = sorted((p for p in profs if float(p.attrs["tilt_deg"]) == 0 and "budget_wall" in p),
                  key=lambda q: (q.attrs["width"], q.attrs["variant"]))
    if not vert:
        return None
    parts, worst = [], 0.0
    for p in vert:
        f, se = -float(p["budget_wall"]), float(p["budget_wall_se"])
        worst = max(worst, abs(f - 1.0))
        cut = float(p["cut_sigma_x_lower"]) - float(p["cut_sigma_x_upper"])
        parts.append(f"{label(p)}: {f:.3f} ± {se:.3f} (lower − upper cut σ_x {cut:+.2f} ρgd)")
    closure = max(abs(float(p["budget_closure"])) for p in vert)
    return Claim("band force budget, vertical bins: share of the band's weight the walls carry",
                 "1 (saturated column, eq. 2)", worst, math.nan,
                 "; ".join(parts) + f"; budget closes to {closure:.1e} of the weight")


def momentum_tilted(profs) -> Claim | None:
    tilted = [p for p in profs if float(p.attrs["tilt_deg"]) > 0]
    if not tilted:
        return None
    return Claim("momentum balance in the tilted bins: max |d tau/dy / cos theta - 1|",
                 "0 (eq. 7)", max(abs(float(p["momentum_balance"])) for p in tilted), math.nan,
                 ", ".join(f"{float(p.attrs['tilt_deg']):g}°: {float(p['momentum_balance']):+.3f}"
                           for p in tilted))


def excluded_runs(profs) -> Claim:
    excl = [f"{label(p)} ({p.attrs['seeds_excluded']})" for p in profs
            if p.attrs.get("seeds_excluded", "none") != "none"]
    return Claim("runs excluded from the profiles (jammed or never steady)", "none",
                 float(len(excl)), math.nan, "; ".join(excl) if excl else "none")


def unsteady_profiles(profs) -> Claim:
    bad = [label(p) for p in profs if not int(p["flux_check"])]
    return Claim("profiles failing the flux condition eq. 1", "none", float(len(bad)),
                 math.nan, ", ".join(bad) if bad else "none")


# --- measured stress fluctuations --------------------------------------------------------
def fluctuation_size(cal: list, par) -> Claim:
    """At the calibration width (the one dtau was fitted at), largest cells."""
    b = float(par.attrs.get("calibration_half_width", math.nan))
    at = [p for p in cal if np.isclose(float(p.attrs["half_width"]), b)] or cal[:1]
    p = at[0]
    fl = float(np.nanmean(p["tau_fluct_std"].values[-1]))
    return Claim(f"measured shear-stress fluctuation, cells {float(p['cell_size'][-1]):g} d, "
                 f"2b = {float(p.attrs['width']):g} (rho g d)", f"dtau = {the_paper.DTAU:g} (fitted, unmeasured)",
                 fl, math.nan, f"{fl / float(par['dtau']):.1f} x our fitted dtau at the same width")


def fluctuation_split(cal: list) -> Claim | None:
    """Column-wide (stick-slip) against local fluctuations, and how the local part falls
    with the cell size (independent cells: as 1/l)."""
    if not cal or "tau_fluct_local_std" not in cal[0]:
        return None
    parts = []
    for p in sorted(cal, key=lambda q: q.attrs["width"]):
        core = np.abs(p["y"].values) <= float(p.attrs["half_width"]) - 1
        cells = p["cell_size"].values
        loc = [float(np.mean(p["tau_fluct_local_std"].values[j][core])) for j in range(len(cells))]
        col = [float(np.mean(p["tau_fluct_column_std"].values[j][core])) for j in range(len(cells))]
        slope = float(np.polyfit(np.log(cells), np.log(loc), 1)[0]) if len(cells) > 1 else math.nan
        parts.append((float(p.attrs["width"]), col[-1], loc[-1], slope))
    return Claim("cell shear-stress std split (largest cells, rho g d): column-wide vs local; "
                 "local ~ l^slope", "(not in the paper)", float(np.mean([s for *_, s in parts])),
                 math.nan, "; ".join(f"2b={w:g}: column {c:.2f}, local {lo:.2f}, slope {s:+.2f}"
                                     for w, c, lo, s in parts)
                 + " (independent local cells: slope -1)")


def yield_picture(cal: list) -> Claim | None:
    """The picture behind eq. 4: the fraction of cells at yield should follow the shear
    rate across the bin (3-d cells): Pearson r between them per width."""
    if not cal or "yield_fraction" not in cal[0]:
        return None
    rs = []
    for p in sorted(cal, key=lambda q: q.attrs["width"]):
        j = int(np.argmin(np.abs(p["cell_size"].values - 3.0)))
        yb, u = p["y_bin"].values, p["u"].values
        rate = np.abs(np.gradient(u, yb))
        frac = np.interp(yb, p["y"].values, p["yield_fraction"].values[j])
        ok = np.isfinite(rate) & np.isfinite(frac)
        r = float(np.corrcoef(rate[ok], frac[ok])[0, 1]) if ok.sum() > 3 else math.nan
        rs.append((float(p.attrs["width"]), r, float(np.nanmax(frac)), float(np.nanmin(frac))))
    good = all(r > 0.5 for _, r, *_ in rs)
    return Claim("fraction of 3-d cells at yield (|tau| >= mu_wall sigma_y) against |du/dy| "
                 "across the bin: Pearson r", "(eq. 4's picture)", float(np.mean([r for _, r, *_ in rs])),
                 math.nan, ("follows the shear rate: " if good else "does not follow it everywhere: ")
                 + ", ".join(f"2b={w:g}: r {r:+.2f} (fraction {lo:.2f}-{hi:.2f})"
                             for w, r, hi, lo in rs))


def fluctuation_scaling(cal: list) -> Claim | None:
    ratios = []
    for p in sorted(cal, key=lambda q: q.attrs["width"]):
        j = int(np.argmin(np.abs(p["cell_size"].values - 3.0)))
        core = np.abs(p["y"].values) <= float(p.attrs["half_width"]) - 1
        ratios.append((float(p.attrs["width"]), float(np.mean(p["tau_fluct_std"].values[j][core]))
                       / float(np.mean(p["sigma_y"].values[core]))))
    if len(ratios) < 2:
        return None
    spread = max(r for _, r in ratios) / min(r for _, r in ratios)
    return Claim("dtau independent of the mean stress: std(cell tau)/sigma_y, cells ~3 d",
                 "dtau independent of 2b", float(np.mean([r for _, r in ratios])), math.nan,
                 ("differs: fluctuations scale with the mean stress ("
                  if spread < 1.5 else "fluctuation/stress ratio varies (")
                 + ", ".join(f"2b={w:g}: {r:.2f}" for w, r in ratios) + ")")


# --- the table ------------------------------------------------------------------------------
def table(beta, par, pred, profs: list, fitsd: list, ng=None) -> list[Claim]:
    by = {_key(d): d for d in profs}
    fby = {_key(f): f for f in fitsd}
    ref_w = reference_width(profs)
    cal = [p for p in profs if p.attrs["variant"] == "free" and float(p.attrs["tilt_deg"]) == 0]
    rows = [beta_mean(beta),
            width_trend(beta, "beta", "plug-parabola beta", fitsd),
            width_trend(beta, "delta_10", "shape-free delta_10", fitsd),
            width_trend(beta, "delta_e", "shape-free delta_e", fitsd),
            model_parameter(par, "alpha", "alpha (fit at calibration scene)"),
            model_parameter(par, "dtau", "dtau (rho g d, fit at calibration scene)"),
            wall_slip(fby, ref_w, "free"), wall_slip(fby, ref_w, "blocked"),
            beta_blocked(fby, ref_w), concentration(by), wall_friction(profs),
            asymmetry(fby, ref_w), momentum_vertical(profs), band_budget(profs),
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
