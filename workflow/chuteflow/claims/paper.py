"""The claims on the paper's statements: beta against the width, the model's parameters
and predictions (and the nonlocal-fluidity comparison), wall slip, rotation, wall friction,
concentration.  Each returns a `Claim` (or None where the scenes it needs were not run)."""
from __future__ import annotations

import math

import numpy as np

from ..core import paper as the_paper
from ..core.stats import se_of_mean
from .verdicts import (
    ASYMMETRY_SLACK,
    PAPER,
    Claim,
    scene_key,
    split_verdict,
    steady_fit,
    verdict,
    width_slope,
)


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
            ses.append(se_of_mean(h) if len(h) >= 3 else err * math.sqrt(n / len(h)))
        slope, slope_se = width_slope(widths, vals, ses)
        scale = max(widths) - min(widths)
        out.append((slope * scale, slope_se * scale))
    return out


# --- the model's parameters and predictions -------------------------------------------
def model_parameter(par, name: str, what: str) -> Claim:
    """A fitted parameter of eq. 4 against the paper's; a fit on a bound says so first."""
    value, se = float(par[name]), float(par[f"{name}_se"])
    on_bound = "at_bound" in par and int(par["at_bound"])
    return Claim(what, f"{PAPER[name][0]:g}", value, se,
                 ("the fit sits on a bound: " if on_bound else "") + verdict(value, se, name))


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
                         f"parameters fitted to the chute, NGF {n_:.3f} with "
                         f"{_ngf_parameters(ng)}; no error estimate, so not a verdict)"))
    beta = ngf_beta(ng)
    if beta is not None:
        out.append(beta)
    return out


def _ngf_parameters(ng) -> str:
    n = int(ng.attrs.get("n_params_ngf", 3))
    where = ("A and mu_s measured on the material"
             if ng.attrs.get("ngf_parameters") == "measured" else "A and mu_s fitted")
    stresses = ng.attrs.get("ngf_stresses", "")
    bound = "; the fit sits on a bound" if int(ng.attrs.get("ngf_at_bound", 0)) else ""
    return ((f"{n} fitted" if n else "none fitted") + f" ({where}; each scene's wall slip"
            + (f"; {stresses.replace('_', ' ')} stresses" if stresses else "") + bound + ")")


def ngf_beta(ng) -> Claim | None:
    """NGF's beta and delta_10 against the DEM's, vertical free bins, and the growth
    from the narrowest to the widest: does the theory carry the width dependence?"""
    t = ng["tilt_deg"].values
    sel = (t == 0) & np.array([not str(n).endswith("blocked") for n in ng["scene"].values])
    if sel.sum() < 2 or "beta_ngf" not in ng:
        return None
    w = ng["width"].values[sel]
    order = np.argsort(w)
    w = w[order]
    b_n, b_d = ng["beta_ngf"].values[sel][order], ng["beta_dem"].values[sel][order]
    d_n, d_d = ng["delta_10_ngf"].values[sel][order], ng["delta_10_dem"].values[sel][order]
    rows = ", ".join(f"{x:g}: {bn:.2f}/{bd:.2f} (δ₁₀ {dn:.2f}/{dd:.2f})"
                     for x, bn, bd, dn, dd in zip(w, b_n, b_d, d_n, d_d))
    grow_n, grow_d = b_n[-1] - b_n[0], b_d[-1] - b_d[0]
    return Claim(f"beta's growth from 2b = {w[0]:g} to {w[-1]:g} predicted by NGF (d)",
                 "(not in the paper)", float(grow_n), math.nan,
                 f"DEM {grow_d:+.2f} d; NGF/DEM beta by width: {rows}; NGF with "
                 f"{_ngf_parameters(ng)}; the DEM's beta here is its mean profile's fit "
                 "(no error: the fits table has it)")


def profile_asymmetry(y, u, half_width) -> tuple[float, float]:
    """beta_lower - beta_upper (per-wall plug-parabola fit) and u(-b)/u(+b) (outer bins)."""
    from ..fit.fits import FitError, fit_shear_zone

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
    return min((scene_key(d) for d in profs),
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
                 vd if steady_fit(f) else "unsteady profile: not a valid measurement")


def beta_blocked(fby: dict, width: float) -> Claim | None:
    fb = fby.get((width, 0.0, "blocked"))
    if fb is None:
        return None
    b = float(fb["beta"])
    se = float(fb["beta_err"]) if "beta_err" in fb else float(fb["beta_se"])
    vd = split_verdict(fb, "beta", "beta") if "beta_per_seed" in fb else verdict(b, se, "beta")
    return Claim(f"beta with rotation blocked, 2b = {width:g} (d)", "≈ 5", b, se,
                 vd if steady_fit(fb) else "unsteady profile: not a valid measurement")


def concentration_layer(d, c=None) -> float:
    """Distance from the wall over which C stays below 95% of the way from its wall
    minimum to the central plateau (mean over |y| < b/4), averaged over both walls
    (the profile's C, or the one given as `c`)."""
    y = d["y"].values
    c = d["C"].values if c is None else np.asarray(c, float)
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


def concentration_layer_se(d) -> float:
    """The layer's standard error from its windows (each window's C profile; windows
    10 d of travel apart are independent, so their scatter over sqrt(n))."""
    if "C_window" not in d or d.sizes.get("window", 0) < 3:
        return math.nan
    vals = np.array([concentration_layer(d, cw) for cw in d["C_window"].values])
    vals = vals[np.isfinite(vals)]
    return se_of_mean(vals) if len(vals) >= 3 else math.nan


def concentration(by: dict, fby: dict | None = None) -> list[Claim]:
    """The concentration layer at the widest vertical bin, with its error, and what the
    paper compares: the concentration layer against the velocity layer (10 d against
    5 d: twice as thick)."""
    widest = max((k for k in by if k[1] == 0 and k[2] == "free"), key=lambda k: k[0])
    d = by[widest]
    thick, se = concentration_layer(d), concentration_layer_se(d)
    rows = [Claim(f"concentration boundary layer at 2b = {widest[0]:g} (d)", "≈ 10", thick, se,
                  verdict(thick, se, "concentration_layer"))]
    f = (fby or {}).get(widest)
    if f is not None and np.isfinite(thick):
        beta = float(f["beta"])
        beta_se = float(f["beta_err"]) if "beta_err" in f else float(f["beta_se"])
        ratio = thick / beta
        r_se = ratio * math.hypot(se / thick if np.isfinite(se) else 0.0, beta_se / beta)
        rows.append(Claim(f"concentration layer over the velocity layer beta at "
                          f"2b = {widest[0]:g}", "≈ 2 (10 d against 5 d)", ratio, r_se,
                          verdict(ratio, r_se, "layer_ratio")))
    return rows


def wall_friction(profs) -> list[Claim]:
    """The effective wall friction angle atan(|F_x|/|F_y|) per vertical free width, with the
    standard error of the walls' friction (not a mean over widths: it falls with 2b)."""
    out = []
    for p in sorted((p for p in profs if float(p.attrs["tilt_deg"]) == 0
                     and p.attrs["variant"] == "free"), key=lambda p: float(p.attrs["width"])):
        mu = 0.5 * (float(p["wall_mu_lower"]) + float(p["wall_mu_upper"]))
        mu_se = 0.5 * math.hypot(float(p["wall_mu_lower_se"]), float(p["wall_mu_upper_se"]))
        deg = math.degrees(math.atan(mu))
        se = math.degrees(mu_se / (1 + mu * mu))
        seeds = str(p.attrs.get("seeds", ""))
        n = len([t for t in seeds.split(",") if t.strip()]) or None
        out.append(Claim(f"effective wall friction angle (deg) at 2b = {p.attrs['width']:g}, "
                         "free rotation", "18 (MD)", deg, se,
                         verdict(deg, se, "wall_friction_deg", n)))
    return out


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

