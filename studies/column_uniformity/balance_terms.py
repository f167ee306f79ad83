"""What the signed momentum balance measures (chuteflow.profile.balance): for every committed study
profile with the along-flow fields, the balance window by window against the sum of its two
terms, the (c^2 - y^2)-weighted along-flow gradient of sigma_x(h, y) inside the band and the
density's excess; the band's budget (walls' share - 1); the gradient over the core |y| <= b/2
and the outer parts; and, per seed, how much more the seeds scatter than their windows.

    PYTHONPATH=workflow python studies/column_uniformity/balance_terms.py

writes balance_terms.md and figures/balance_terms.png beside this file.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from chuteflow.lab import campaign as balance
from chuteflow.lab import open_dataset

HERE = Path(__file__).resolve().parent
STUDIES = HERE.parent
SETS = (("widths", "pymunk, lid, band 2b from the plate"),
        ("margins", "pymunk, lid, band 2 × 2b from the ends (the default)"),
        ("margins/convergence", "pymunk, lid, band 3 × 2b from the ends"),
        ("full_column", "pymunk, free surface, band 2b from the plate"),
        ("lammps", "LAMMPS, lid, band 2b from the ends"),
        ("lammps/full_column", "LAMMPS, free surface, band 2b from the plate"))


def rows():
    for name, what in SETS:
        for path in sorted((STUDIES / name / "profiles").glob("w*_t0_*_free.nc")):
            prof = open_dataset(path)
            terms = balance.window_terms(prof, float(prof.attrs.get("wall_exclusion", 2.0)))
            yield name, what, prof, terms


def pm(m, se, scale=100.0):
    return f"{scale * m:+.1f} ± {scale * se:.1f}"


def main() -> str:
    lines = ["# What the signed momentum balance measures\n",
             ("Made by `PYTHONPATH=workflow python studies/column_uniformity/balance_terms.py` "
             "from the committed group profiles (`chuteflow.profile.balance`). All terms in % of the "
             "band's weight per length, mean over seeds ± their standard error (with < 3 seeds: "
             "over windows, marked w, which misses the realisation's own variance). "
             "Balance: the profile stage's signed balance (least-squares slope of τ(y) over "
             "|y| ≤ b − 2, minus 1). Predicted: the (c² − y²)-weighted along-flow gradient "
             "dσ_x/dh at each y inside the band plus the density's weighted excess ρ/ρ_b − 1, "
             "the balance's two terms by momentum along the flow. Walls: the band's budget "
             "(walls' share of its weight − 1). Core/outer: dσ_x/dh over |y| ≤ b/2 and "
             "|y| > b/2. r: the window-by-window correlation of balance and predicted. "
             "Seed scatter: the seeds' spread over what their windows' spread implies "
             "(balance; core gradient), with ≥ 3 seeds also the lag-1 correlation of consecutive "
             "windows about their seed's mean (−1/3 for 4 independent windows) and the "
             "intraclass correlation, the between-seed share of the variance (balance; core "
             "gradient). dσ_x/dh at each y is the band's end-cut difference over its length "
             "(its average along the flow, from the cuts' contacts). Balance − predicted: "
             "paired window by window.\n"),
             ("| study | 2b | seeds × windows | balance | predicted | density | walls | "
              "core dσ_x/dh | outer dσ_x/dh | balance − predicted | r | seed scatter |"),
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9.2, 4.0))
    for name, what, prof, t in rows():
        seeds = prof["seed"].values
        n_seeds = len(np.unique(seeds))
        ms = {k: balance.seed_mean_se(v, seeds) for k, v in t.items()}
        mark = "" if ms["balance"][2] == "seeds" else " w"
        r = float(np.corrcoef(t["balance"], t["predicted"])[0, 1])
        sc = tuple(balance.seed_scatter(t[k], seeds) for k in ("balance", "gradient_core"))
        scs = "—" if math.isnan(sc[0]) else f"{sc[0]:.1f}; {sc[1]:.1f}"
        if n_seeds >= 3:
            lag, icc = balance.seed_persistence(t["balance"], seeds)
            _, icc_core = balance.seed_persistence(t["gradient_core"], seeds)
            scs += f" (lag-1 {lag:+.2f}, ICC {icc:.2f}; {icc_core:.2f})"
        d = balance.seed_mean_se(t["balance"] - t["predicted"], seeds)   # paired by window
        resid = pm(*d[:2]) + mark + f" (z {d[0] / d[1]:+.1f})"
        lines.append(f"| {name} ({what}) | {prof.attrs['width']:g} | {n_seeds} × "
                     f"{len(seeds) // n_seeds} | " + " | ".join(
                         pm(*ms[k][:2]) + mark for k in
                         ("balance", "predicted", "density", "walls", "gradient_core",
                          "gradient_outer")) + f" | {resid} | {r:.2f} | {scs} |")
        if name == "margins":
            w = prof.attrs["width"]
            ax.plot(100 * t["predicted"], 100 * t["balance"], "o", ms=3, mfc="none",
                    label=f"2b = {w:g} ({n_seeds} seeds × 4 windows)")
            u = np.unique(seeds)
            core = [t["gradient_core"][seeds == s].mean() for s in u]
            outer = [t["gradient_outer"][seeds == s].mean() for s in u]
            bx.plot(100 * np.array(core), 100 * np.array(outer), "o", ms=4, label=f"2b = {w:g}")
    lim = (-40, 30)
    ax.plot(lim, lim, "k-", lw=0.8, label="balance = predicted")
    ax.set_xlim(lim)
    ax.set_ylim(lim)
    ax.set_xlabel("predicted: weighted dσ_x/dh + density excess (% of the weight)")
    ax.set_ylabel("signed momentum balance (% of the weight)")
    ax.set_title("each window of the default's campaign (band 2 × 2b from the ends)", fontsize=8)
    ax.legend(fontsize=7)
    bx.axhline(0, color="0.6", lw=0.6)
    bx.axvline(0, color="0.6", lw=0.6)
    bx.set_xlabel("core |y| ≤ b/2: dσ_x/dh in the band (% of ρ_b g)")
    bx.set_ylabel("outer |y| > b/2: dσ_x/dh in the band (% of ρ_b g)")
    bx.set_title("each seed: the cross-section's σ_x redistribution along the flow", fontsize=8)
    bx.legend(fontsize=7)
    fig.tight_layout()
    (HERE / "figures").mkdir(exist_ok=True)
    fig.savefig(HERE / "figures" / "balance_terms.png", dpi=120)
    text = "\n".join(lines) + "\n"
    (HERE / "balance_terms.md").write_text(text)
    return text


if __name__ == "__main__":
    print(main())
