"""beta(2b) beyond the paper's widths (issue 38, item 6): does the shear zone keep growing,
saturate, or follow a law?  Laws fitted to the widths campaign (2b = 10-44, lid scene,
8-11 seeds) predict 2b = 64 (and 100) before those runs are read; the periodic column's
2b = 64 (studies/periodic/beyond/: the pipeline's profile and fit, two seeds, errors from the
seed-level variance of the nearest width, 44) then says which law survives.

    python studies/periodic/beyond.py      # beyond.md, figures/beyond.png

The laws, in b = half the width: linear a + c b; a power c b^p; a + c b^(1/3) (the creeping
layer of NGF with the wall at mu_s, (A^2 b / mu_w)^(1/3): studies/mechanism/README.md); a
saturation w_inf (1 - exp(-b / l)); and for delta_10 the Coulomb layer b (1 - mu_s / mu_w) plus
a constant, whose slope is not fitted: mu_w is each width's measured stress ratio at the walls,
mu_s the material's (data/rheology.nc).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from chuteflow.lab import campaign, open_dataset
from scipy import optimize, stats

HERE = Path(__file__).parent
ROOT = HERE.parent.parent
CAMPAIGN = ROOT / "studies" / "margins"
BEYOND = HERE / "beyond"
WIDTHS = (10, 16, 28, 44)
PREDICT = (64.0, 100.0)


def mu_wall(prof) -> float:
    """|tau|/P in the bins within 0.5 d of the walls (mean of both)."""
    P = 0.5 * (prof["sigma_x"].values + prof["sigma_y"].values)
    mu = np.abs(prof["tau"].values) / P
    b = float(prof.attrs["half_width"])
    return float(np.nanmean(mu[(b - np.abs(prof["y"].values)) < 0.5]))


def campaign_points() -> dict:
    out = {}
    for w in WIDTHS:
        f = open_dataset(CAMPAIGN / "fits" / f"w{w}_t0_lid_free.nc")
        p = open_dataset(CAMPAIGN / "profiles" / f"w{w}_t0_lid_free.nc")
        out[float(w)] = {"beta": (float(f["beta"]), float(f["beta_err"])),
                         "delta_10": (float(f["delta_10"]), float(f["delta_10_err"])),
                         "mu_wall": mu_wall(p)}
    return out


def beyond_points() -> dict:
    """The periodic column's widths beyond 44, their errors from the seed-level variance of
    the nearest width the campaign measured."""
    var = open_dataset(ROOT / "data" / "seed_variance.nc", stage=None)
    out = {}
    for f in sorted((BEYOND / "fits").glob("w*_t0_periodic_free.nc")):
        fit = open_dataset(f)
        prof = open_dataset(BEYOND / "profiles" / f.name)
        w = float(prof.attrs["width"])
        near = float(min(var["width"].values, key=lambda x: abs(x - w)))
        seeds = len(np.unique(prof["seed"].values))
        windows = prof.sizes["window"] / seeds
        out[w] = {q: (float(fit[q]), campaign.model_se_for(var, near, q, seeds, windows))
                  for q in ("beta", "delta_10")}
        out[w] |= {"mu_wall": mu_wall(prof), "seeds": seeds, "near": near}
    return out


LAWS = {
    "linear a + c b": (lambda b, a, c: a + c * b, (1.0, 0.2)),
    "power c b^p": (lambda b, c, p: c * b ** p, (1.0, 0.7)),
    "a + c b^(1/3)": (lambda b, a, c: a + c * np.cbrt(b), (0.0, 2.0)),
    "saturating w (1 - exp(-b/l))": (lambda b, w, ell: w * (1 - np.exp(-b / ell)), (10.0, 20.0)),
}


def fit_law(f, p0, b, v, e):
    par, cov = optimize.curve_fit(f, b, v, p0=p0, sigma=e, absolute_sigma=True, maxfev=20000)
    chi2 = float(np.sum(((f(b, *par) - v) / e) ** 2))
    return par, cov, chi2


def predicted(f, par, cov, b, n: int = 4000, seed: int = 0):
    """The law's value at b and its standard error over the parameters' covariance."""
    rng = np.random.default_rng(seed)
    draws = rng.multivariate_normal(par, cov, n)
    with np.errstate(all="ignore"):
        vals = np.array([f(b, *d) for d in draws])
    return float(f(b, *par)), float(np.nanstd(vals))


def coulomb(mu_s: float, pts: dict) -> tuple[float, float, float]:
    """delta_10 = a + b (1 - mu_s / mu_w): the one constant a (weighted mean), its error, chi2."""
    b = np.array([w / 2 for w in pts])
    v = np.array([pts[w]["delta_10"][0] for w in pts])
    e = np.array([pts[w]["delta_10"][1] for w in pts])
    layer = b * (1 - mu_s / np.array([pts[w]["mu_wall"] for w in pts]))
    wgt = 1 / e ** 2
    a = float(np.sum(wgt * (v - layer)) / np.sum(wgt))
    return a, float(1 / math.sqrt(np.sum(wgt))), float(np.sum(((v - layer - a) / e) ** 2))


def law_rows(q: str, pts: dict, far: dict, curves: dict) -> list[str]:
    b = np.array([w / 2 for w in pts])
    v = np.array([pts[w][q][0] for w in pts])
    e = np.array([pts[w][q][1] for w in pts])
    rows = [f"## {q}", "", "| law | parameters | χ² (dof 2) | p | at 2b = 64 | at 2b = 100 |"
            + "".join(f" measured {w:g} | z |" for w in far),
            "|---|---|---|---|---|---|" + "---|---|" * len(far)]
    for name, (f, p0) in LAWS.items():
        par, cov, chi2 = fit_law(f, p0, b, v, e)
        curves[(q, name)] = (f, par)
        row = (f"| {name} | {', '.join(f'{x:.3g}' for x in par)} | {chi2:.2f} | "
               f"{stats.chi2.sf(chi2, 2):.3f} | "
               + " | ".join("{:.2f} ± {:.2f}".format(*predicted(f, par, cov, w / 2))
                            for w in PREDICT) + " |")
        for w in far:
            m, s = predicted(f, par, cov, w / 2)
            mv, me = far[w][q]
            row += f" {mv:.2f} ± {me:.2f} | {(mv - m) / math.hypot(me, s):+.2f} |"
        rows.append(row)
    return rows


def main(argv=None) -> int:
    pts, far = campaign_points(), beyond_points()
    mu_s = float(open_dataset(ROOT / "data" / "rheology.nc", stage=None)["mu_s"])
    lines = ["# β(2b) beyond the paper's widths", "",
             ("Generated by `python studies/periodic/beyond.py`. Laws fitted to the widths "
              "campaign (`studies/margins/`, 2b = 10–44, the lid scene, reported errors) and "
              "their predictions at 2b = 64 and 100 (± the parameters' covariance); then the "
              "periodic column beyond 44 (`beyond/`: the pipeline's profile and fit; "
              + (", ".join(f"2b = {w:g}: {far[w]['seeds']} seeds" for w in far) or "none yet")
              + "; errors from the seed-level variance of the nearest campaign width, "
              "`data/seed_variance.nc`) against each prediction. b = 2b / 2 in d."), ""]
    curves = {}
    for q in ("beta", "delta_10"):
        lines += law_rows(q, pts, far, curves)
        if q == "delta_10":
            a, ae, chi2 = coulomb(mu_s, pts)
            row = (f"| Coulomb layer a + b (1 − μ_s/μ_w), slope not fitted | a = {a:.3g} | "
                   f"{chi2:.2f} (dof 3) | {stats.chi2.sf(chi2, 3):.3f} | (needs μ_w) | "
                   "(needs μ_w) |")
            for w in far:
                layer = w / 2 * (1 - mu_s / far[w]["mu_wall"])
                mv, me = far[w][q]
                row += (f" {mv:.2f} ± {me:.2f} (law {a + layer:.2f}) | "
                        f"{(mv - a - layer) / math.hypot(me, ae):+.2f} |")
            lines.append(row)
        lines.append("")
    lines += ["The walls' stress ratio μ_w (|τ|/P within 0.5 d of them): "
              + ", ".join(f"2b = {w:g}: {pts[w]['mu_wall']:.3f}" for w in pts)
              + "".join(f", periodic 2b = {w:g}: {far[w]['mu_wall']:.3f}" for w in far)
              + f"; μ_s = {mu_s:.4f}.", ""]
    (HERE / "beyond.md").write_text("\n".join(lines))
    figure(pts, far, curves, HERE / "figures" / "beyond.png")
    print("\n".join(lines))
    return 0


def figure(pts, far, curves, path: Path) -> None:
    path.parent.mkdir(exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    wx = np.linspace(6, 104, 200)
    for ax, q, lab in zip(axes, ("beta", "delta_10"), ("β (d)", "δ₁₀ (d)")):
        w = np.array(list(pts))
        ax.errorbar(w, [pts[x][q][0] for x in w], yerr=[pts[x][q][1] for x in w], fmt="o",
                    color="k", ms=4, capsize=2, label="lid scene, widths campaign (fitted)")
        if far:
            wf = np.array(list(far))
            ax.errorbar(wf, [far[x][q][0] for x in wf], yerr=[far[x][q][1] for x in wf],
                        fmt="s", color="C3", ms=5, capsize=2,
                        label="periodic column (not fitted)")
        for k, name in enumerate(LAWS):
            f, par = curves[(q, name)]
            with np.errstate(all="ignore"):
                ax.plot(wx, f(wx / 2, *par), color=f"C{k}", lw=1, label=name)
        ax.axhline(5, color="0.6", ls=":", lw=0.8)
        ax.set_xlabel("bin width 2b (d)")
        ax.set_ylabel(lab)
        ax.set_xlim(0, 106)
    axes[0].legend(fontsize=6, frameon=False)
    axes[0].set_title("laws fitted to 2b = 10–44, extended", fontsize=9)
    axes[1].set_title("the shape-free width", fontsize=9)
    fig.savefig(path, dpi=150)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
