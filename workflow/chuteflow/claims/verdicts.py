"""The verdict machinery of the claims table: the paper's values and our tolerances
(PAPER, declared once), a `Claim` row, and how ours is judged against the paper's value
(agrees / differs / undecided at n seeds), on the whole and on the seed halves."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core import lsq
from ..core import paper as the_paper
from ..core.stats import se_of_mean

# The paper's values (section / figure) and the tolerance within which we call ours
# "agrees" (relative, unless noted); a verdict also agrees within 2 standard errors.
PAPER = {
    "beta": (the_paper.BETA, 0.2),                    # shear-zone thickness (experiment, Fig. 6)
    "alpha": (the_paper.ALPHA, 0.2),                  # eq. 4, fitted at 2b = 16
    "dtau": (the_paper.DTAU, 0.2),                    # eq. 4, rho g d
    "slip_free": (the_paper.SLIP_FREE, 0.15),         # wall slip velocity, MD in a 15 d bin
    "slip_blocked": (the_paper.SLIP_BLOCKED, 0.15),   # the same with rotation blocked
    "concentration_layer": (the_paper.CONCENTRATION_LAYER, 0.3),
    "layer_ratio": (the_paper.CONCENTRATION_LAYER / the_paper.BETA, 0.3),  # 10 d / 5 d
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


def _distance(diff: float, se: float) -> str:
    """How far ours lies from the paper's value in its own standard errors, said beside a
    verdict that rests on the tolerance."""
    return f", {abs(diff) / se:.0f} se from the paper's value" if se > 0 and np.isfinite(se) else ""


def seeds_to_decide(diff: float, se: float, tol: float, n_seeds: int | None) -> int | None:
    """The seeds at which +-2 se (shrinking as 1/sqrt(n)) clears the tolerance's edge; None
    when that cannot be said (no seeds or error) and 0 on the edge itself, where more seeds
    are no answer (over 100 x n_seeds)."""
    edge = abs(abs(diff) - tol)
    if not n_seeds or edge <= 0 or not se > 0:
        return None
    need = int(math.ceil(n_seeds * (2 * se / edge) ** 2))
    return 0 if need > 100 * n_seeds else need


def undecided(diff: float, se: float, tol: float, n_seeds: int | None) -> str:
    """Undecided against the tolerance; the text also says how many standard errors ours
    lies from the paper's value, which a tolerance verdict alone would hide."""
    at = f" at {n_seeds} seeds" if n_seeds else ""
    need = seeds_to_decide(diff, se, tol, n_seeds)
    far = _distance(diff, se)
    if need == 0:
        return (f"undecided{at} ({diff:+.2g}{far}; on the tolerance's edge ±{tol:.2g}: no "
                "practical number of seeds decides it)")
    if need:
        return (f"undecided{at} ({diff:+.2g}{far}, against a tolerance of ±{tol:.2g}; "
                f"≈ {need} seeds would decide)")
    return f"undecided{at} ({diff:+.2g}{far})"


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
        se_h = se_of_mean(h) if len(h) >= 3 else err * math.sqrt(n / len(h))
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
    """The scene's name in a claim or a figure title: its width, or its tilt."""
    t = float(ds.attrs["tilt_deg"])
    return (f"2b = {ds.attrs['width']:g}" if t == 0 else f"θ = {t:g}°") + (
        " (rot. blocked)" if ds.attrs.get("variant") == "blocked" else "")


def scene_key(ds) -> tuple:
    return (float(ds.attrs["width"]), float(ds.attrs["tilt_deg"]), ds.attrs["variant"])


def steady_fit(f) -> bool:
    return bool(int(f["profile_steady"]))

