"""The claims on our own runs: momentum balance, the band's force budget, excluded and
unsteady runs, and the measured stress fluctuations behind eq. 4's dtau."""
from __future__ import annotations

import math

import numpy as np

from ..core import paper as the_paper
from .verdicts import MOMENTUM_TOL, Claim, label, scene_key, seeds_to_decide


# --- checks of our own runs -------------------------------------------------------------
def _within_tol(m: float, se: float, tol: float) -> str:
    """As verdicts.verdict: 'within' when m ± 2 se lies inside ±tol, 'exceeds' when wholly
    beyond it, else (or without a finite se) 'undecided'."""
    if not math.isfinite(se):
        return "undecided"
    if abs(m) + 2 * se <= tol:
        return "within"
    return "exceeds" if abs(m) - 2 * se > tol else "undecided"


def _reported_error(p, fby: dict, q: str = "momentum_balance") -> float:
    """The reported error of a profile's quantity `q`: its fit file's `{q}_err` (the
    largest of bootstrap, between-seed and seed-level variance model: what another
    realisation gives) where the fit has one, else the profile's own standard error (windows
    and the seeds run, which a 2-seed run understates)."""
    errs = [float(p[f"{q}_se"])]
    f = fby.get(scene_key(p))
    if f is not None and f"{q}_err" in f:
        errs.append(float(f[f"{q}_err"]))
    finite = [e for e in errs if math.isfinite(e)]
    return max(finite) if finite else math.nan


def momentum_vertical(profs, fby: dict | None = None) -> Claim:
    """eq. 2 in the vertical bins: each width's signed balance within MOMENTUM_TOL at ±2 of
    its reported error (`fby`: the fit files by scene key)."""
    fby = fby or {}
    vert = sorted((p for p in profs if float(p.attrs["tilt_deg"]) == 0),
                  key=lambda q: (q.attrs["width"], q.attrs["variant"]))
    worst = max(vert, key=lambda p: abs(float(p["momentum_balance"])))
    err = abs(float(worst["momentum_balance"]))
    mb = {label(p): (float(p["momentum_balance"]), _reported_error(p, fby)) for p in vert}
    state = {k: _within_tol(m, se, MOMENTUM_TOL) for k, (m, se) in mb.items()}
    bad = [k for k, v in state.items() if v == "exceeds"]
    open_ = [k for k, v in state.items() if v == "undecided"]
    if bad:
        head = f"exceeds {MOMENTUM_TOL:.0%} at {', '.join(bad)}"
    elif open_:
        head = f"undecided at {', '.join(open_)} (±2 se straddle {MOMENTUM_TOL:.0%})"
    else:
        head = f"within {MOMENTUM_TOL:.0%} at every width (±2 se)"
    seeds = {label(p): len(str(p.attrs.get("seeds", "")).split(",")) if p.attrs.get("seeds")
             else None for p in vert}

    def width(k, m, se):
        text = f"{k.replace('2b = ', '2b=')}: {m:+.3f}±{se:.3f}"
        need = (seeds_to_decide(m, se, MOMENTUM_TOL, seeds[k]) if state[k] == "undecided"
                else None)
        if need is None:
            return text
        # the seeds that would decide it, as the other verdicts say (verdicts.undecided)
        return text + (f" ({seeds[k]} seeds; ≈ {need} would decide)" if need else
                       f" ({seeds[k]} seeds; on the edge: no practical number decides)")

    return Claim("momentum balance in the vertical bins: max |d tau/dy / cos theta - 1|",
                 "0 (eq. 2)", err, mb[label(worst)][1], f"{head}: " + ", ".join(
                     width(k, m, se) for k, (m, se) in mb.items()))


def band_budget(profs, fby: dict | None = None) -> Claim | None:
    """The band's force budget in the vertical bins, from its contacts: the share of its
    weight the walls carry (1: uniform band) with its reported error (`fby`: the fit files
    by scene key; the profile's own error where a fit has none), the cut that carries the
    rest, the closure."""
    fby = fby or {}
    vert = sorted((p for p in profs if float(p.attrs["tilt_deg"]) == 0 and "budget_wall" in p),
                  key=lambda q: (q.attrs["width"], q.attrs["variant"]))
    what = "band force budget, vertical bins: share of the band's weight the walls carry"
    if not vert and any(p.attrs.get("column") == "periodic" for p in profs):
        return Claim(what, "1 (saturated column, eq. 2)", math.nan, math.nan,
                     "not measured: a periodic column has no ends, so no cuts along x (its "
                     "walls' load servo sets their share: the run files' control_*)")
    if not vert:
        return None
    parts, worst, worst_se = [], 0.0, math.nan
    for p in vert:
        f, se = -float(p["budget_wall"]), _reported_error(p, fby, "budget_wall")
        if abs(f - 1.0) >= worst:
            worst, worst_se = abs(f - 1.0), se
        cut = float(p["cut_sigma_x_lower"]) - float(p["cut_sigma_x_upper"])
        parts.append(f"{label(p)}: {f:.3f} ± {se:.3f} (lower − upper cut σ_x {cut:+.2f} ρgd)")
    closure = max(abs(float(p["budget_closure"])) for p in vert)
    return Claim(what, "1 (saturated column, eq. 2)", worst, worst_se,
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

