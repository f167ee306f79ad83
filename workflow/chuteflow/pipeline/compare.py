"""Two results side by side: `python -m chuteflow compare A B [--out DIR]`.

A and B are results folders (results/, results/<run_name>/ or a committed study folder:
anything with fits/ and profiles/) or single fit files (…/fits/<scene>.nc, whose profile is
…/profiles/<scene>.nc).  For every scene both hold (between two columns of the same scenes,
a lid campaign and a periodic one, every width, tilt and variant both hold): β, δ₁₀, u_wall
and U∞ with their reported errors (the `_err` of the fit files, which cover another
realisation), the difference in combined errors z, and the rms difference of u(y) against
the rms of the combined standard errors; then the joint χ² of the z over the two widths β
and δ₁₀, so a reader can tell chance from a change (a scene's β and δ₁₀ are correlated, so
its p is a guide, not a test at a stated level).  With --out, compare.md and compare.png
(u(y) of A and B per scene, with their standard-error bands).
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from ..core.io import ResultFileError, open_dataset
from ..core.scene import COLUMNS

QUANTITIES = (("beta", "β (d)"), ("delta_10", "δ₁₀ (d)"), ("u_wall", "u_wall"),
              ("u_inf", "U∞"))
JOINT = ("beta", "delta_10")   # the widths: the joint chi-square is over these


def scenes_of(path: Path) -> dict[str, tuple[Path, Path]]:
    """{label: (fit file, profile file)} of a results folder or of one fit file."""
    path = Path(path)
    if path.is_file():
        prof = path.parent.parent / "profiles" / path.name
        return {path.stem: (path, prof)}
    fits = path / "fits"
    if not fits.is_dir():
        raise ResultFileError(f"{path}: neither a fit file nor a results folder with fits/")
    return {f.stem: (f, path / "profiles" / f.name) for f in sorted(fits.glob("w*.nc"))}


def pairs(a: Path, b: Path) -> list[tuple[str, tuple[Path, Path], tuple[Path, Path]]]:
    """(label, A's files, B's files) of what is compared: the scenes both folders hold, or
    the two files given."""
    sa, sb = scenes_of(a), scenes_of(b)
    if Path(a).is_file() or Path(b).is_file():
        if len(sa) != 1 or len(sb) != 1:
            raise ResultFileError("compare: give two folders or two fit files, not one of each")
        (na, fa), (nb, fb) = next(iter(sa.items())), next(iter(sb.items()))
        return [(na if na == nb else f"{na} vs {nb}", fa, fb)]
    shared = sorted(set(sa) & set(sb))
    if shared:
        return [(s, sa[s], sb[s]) for s in shared]
    # two columns of the same scenes (a lid campaign against a periodic one): pair by width,
    # tilt and variant
    ka, kb = ({_without_column(n): n for n in side} for side in (sa, sb))
    across = sorted(set(ka) & set(kb))
    if not across:
        raise ResultFileError(f"compare: {a}/fits and {b}/fits share no scene (A has "
                              f"{', '.join(sa) or 'none'}; B has {', '.join(sb) or 'none'})")
    return [(f"{ka[k]} vs {kb[k]}", sa[ka[k]], sb[kb[k]]) for k in across]


def _without_column(group: str) -> str:
    """A group's name without its column (w16_t0_lid_free -> w16_t0_free)."""
    return re.sub(rf"_(?:{'|'.join(COLUMNS)})_", "_", group)


def fit_values(fit_path: Path) -> dict[str, tuple[float, float]]:
    """{quantity: (value, reported error)} of a fit file."""
    f = open_dataset(fit_path, "fit", require=("beta", "beta_err"))
    out = {}
    for q, _ in QUANTITIES:
        if q == "u_wall" and q not in f:
            v = 0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"]))
        else:
            v = float(f[q])
        out[q] = (v, float(f[f"{q}_err"]) if f"{q}_err" in f else math.nan)
    f.close()
    return out


def profile_values(prof_path: Path):
    """(y, u, u_se) of a profile file, or None if it is missing."""
    if not Path(prof_path).exists():
        return None
    p = open_dataset(prof_path, "profile", require=("u", "u_se"))
    out = (p[p["u"].dims[0]].values, p["u"].values, p["u_se"].values)
    p.close()
    return out


def z_of(a: tuple[float, float], b: tuple[float, float]) -> float:
    """B − A in combined errors."""
    s = math.hypot(a[1], b[1])
    return (b[0] - a[0]) / s if s > 0 else math.nan


def rms_du(pa, pb) -> tuple[float, float]:
    """rms of u_B − u_A and rms of the combined standard errors, on A's bins (B's profile
    interpolated where the bins differ)."""
    if pa is None or pb is None:
        return math.nan, math.nan
    ya, ua, sa = pa
    yb, ub, sb = pb
    if ya.shape != yb.shape or not np.allclose(ya, yb):
        ub, sb = np.interp(ya, yb, ub), np.interp(ya, yb, sb)
    return (float(np.sqrt(np.nanmean((ub - ua) ** 2))),
            float(np.sqrt(np.nanmean(sa ** 2 + sb ** 2))))


def compare(a: Path, b: Path) -> dict:
    """Every compared scene's values, z and u(y) differences, and the joint χ²."""
    rows, zs = [], []
    for label, (fa, pa_path), (fb, pb_path) in pairs(a, b):
        va, vb = fit_values(fa), fit_values(fb)
        z = {q: z_of(va[q], vb[q]) for q, _ in QUANTITIES}
        pa, pb = profile_values(pa_path), profile_values(pb_path)
        du, su = rms_du(pa, pb)
        rows.append({"scene": label, "a": va, "b": vb, "z": z, "rms_du": du, "rms_se": su,
                     "profiles": (pa, pb)})
        zs += [z[q] for q in JOINT if np.isfinite(z[q])]
    zs = np.array(zs)
    return {"rows": rows, "chi2": float(np.sum(zs ** 2)), "dof": len(zs),
            "max_abs_z": float(np.abs(zs).max()) if len(zs) else math.nan}


def p_value(chi2: float, dof: int) -> float:
    from scipy.stats import chi2 as chi2_dist

    return float(chi2_dist.sf(chi2, dof)) if dof else math.nan


def markdown(res: dict, a: Path, b: Path) -> str:
    head = ("| scene | " + " | ".join(f"{name} A | {name} B | z" for _, name in QUANTITIES)
            + " | rms Δu (rms σ) |")
    out = [(f"A = `{a}`, B = `{b}`; values ± their reported errors (fit files' `_err`); "
            "z = (B − A) / combined error."), "", head,
           "|---" * (1 + 3 * len(QUANTITIES) + 1) + "|"]
    for r in res["rows"]:
        cells = []
        for q, _ in QUANTITIES:
            (va, ea), (vb, eb) = r["a"][q], r["b"][q]
            cells += [f"{va:.3f} ± {ea:.3f}", f"{vb:.3f} ± {eb:.3f}", f"{r['z'][q]:+.2f}"]
        out.append(f"| {r['scene']} | " + " | ".join(cells)
                   + f" | {r['rms_du']:.3f} ({r['rms_se']:.3f}) |")
    p = p_value(res["chi2"], res["dof"])
    out += ["", f"Joint χ² of β and δ₁₀ = {res['chi2']:.2f} over {res['dof']} differences "
            f"(p = {p:.3f}; largest |z| {res['max_abs_z']:.2f}): "
            + ("consistent with chance." if not p < 0.01 else "B differs from A (p < 0.01).")]
    return "\n".join(out) + "\n"


def figure(res: dict, out_png: Path, labels=("A", "B")) -> None:
    """u(y) of A and B per compared scene, with their standard-error bands."""
    from ..figures.common import plt, save

    rows = [r for r in res["rows"] if all(p is not None for p in r["profiles"])]
    if not rows:
        return
    n = len(rows)
    ncol = min(n, 4)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.6 * ncol, 2.7 * nrow), squeeze=False,
                             constrained_layout=True)
    for ax, r in zip(axes.flat, rows):
        for (y, u, se), lab, c in zip(r["profiles"], labels, ("C0", "C3")):
            ax.plot(y, u, color=c, lw=1.2, label=lab)
            ax.fill_between(y, u - se, u + se, color=c, alpha=0.25, lw=0)
        # a pair across columns names both scenes: one per line, so titles never overlap
        name = r["scene"].replace(" vs ", "\nvs ")
        ax.set_title(f"{name}\nβ z = {r['z']['beta']:+.1f}", fontsize=7)
        ax.set_xlabel("y / d")
        ax.set_ylabel("u / V")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(frameon=False, fontsize=6, loc="lower center")
    save(fig, [out_png], dpi=150)


def run(a: str, b: str, out: str | None = None) -> str:
    """The comparison as markdown (printed by the command); with `out`, also written there
    as compare.md beside compare.png."""
    a_path, b_path = Path(a), Path(b)
    res = compare(a_path, b_path)
    text = markdown(res, a_path, b_path)
    if out:
        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        (d / "compare.md").write_text(f"`python -m chuteflow compare {a} {b}`\n\n{text}")
        figure(res, d / "compare.png", labels=(f"A: {a}", f"B: {b}"))
    return text
