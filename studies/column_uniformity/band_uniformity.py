"""Is sigma_x constant along the measured band?  For every committed lid-scene study and the
free-surface columns: sigma_x(h) averaged over each seed's windows inside the band, its change
from the band's lower to its upper end (a straight line fitted per seed; mean over seeds ±
their standard error) and the largest deviation of the seed-mean profile from its band mean.

    PYTHONPATH=workflow python studies/column_uniformity/band_uniformity.py

writes band_uniformity.md beside this file.  The band's force budget ties the change to the
momentum balance: walls carrying a share f of the band's weight leave (1 - f) of it to the
difference of the end cuts, i.e. sigma_x(lower) - sigma_x(upper) = (1 - f) rho g L."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from chuteflow.lab import open_dataset

HERE = Path(__file__).resolve().parent
STUDIES = HERE.parent
SETS = (("widths", "lid scene, band 2b from the plate", "lid"),
        ("margins", "lid scene, band 2 × 2b from plate and lid (the default)", "lid"),
        ("full_column", "free-surface column, band 2b from the plate", "full"))


def band_rows(prof) -> dict:
    h = prof["h"].values
    inband = (h >= prof.attrs["band_h_lo"]) & (h <= prof.attrs["band_h_hi"])
    hb = h[inband]
    per_window = prof["col_sigma_x_window"].values[:, inband]
    seed = prof["seed"].values
    per_seed = np.array([per_window[seed == s].mean(axis=0) for s in np.unique(seed)])
    change = np.array([np.polyfit(hb, s, 1)[0] * (hb[-1] - hb[0]) / s.mean()
                       for s in per_seed])             # upper minus lower end, relative
    mean_profile = per_seed.mean(axis=0)
    n = len(per_seed)
    return {"n": n, "lo": hb[0], "hi": hb[-1], "sigma_x": float(mean_profile.mean()),
            "change": 100 * float(change.mean()),
            "change_se": (100 * float(change.std(ddof=1)) / math.sqrt(n)) if n > 1 else math.nan,
            "max_dev": 100 * float(np.max(np.abs(mean_profile / mean_profile.mean() - 1))),
            # what the budget implies: -(1 - f) rho g L / sigma_x, f the walls' share
            "implied": -100 * (1 + float(prof["budget_wall"])) * prof.attrs["rho_bulk_sim"]
            * (prof.attrs["band_h_hi"] - prof.attrs["band_h_lo"]) / float(mean_profile.mean())}


def main() -> str:
    lines = ["# σ_x along the measured band\n",
             ("Made by `python studies/column_uniformity/band_uniformity.py` from the committed "
             "group profiles. Change: σ_x at the band's upper end against its lower end "
             "(a line fitted per seed), mean over seeds ± their standard error; max dev: the "
             "largest deviation of the seed-mean σ_x(h) from its band mean (includes the "
             "profile's noise). Implied: the change the band's force budget asks for, "
             "−(1 − f) ρgL/σ_x with f the share of the band's weight the walls carry and L "
             "the band's length.\n"),
             ("| study | 2b | seeds | band h (d) | σ_x (ρgd) | change along the band (%) | "
             "implied by the walls' share (%) | max dev (%) |"),
             "|---|---|---|---|---|---|---|---|"]
    for name, what, column in SETS:
        for path in sorted((STUDIES / name / "profiles").glob(f"w*_t0_{column}_free.nc")):
            prof = open_dataset(path)
            r = band_rows(prof)
            se = "" if math.isnan(r["change_se"]) else f" ± {r['change_se']:.2f}"
            lines.append(f"| {name} ({what}) | {prof.attrs['width']:g} | {r['n']} | "
                         f"{r['lo']:.0f}–{r['hi']:.0f} | {r['sigma_x']:.2f} | "
                         f"{r['change']:+.2f}{se} | {r['implied']:+.2f} | {r['max_dev']:.2f} |")
    text = "\n".join(lines) + "\n"
    (HERE / "band_uniformity.md").write_text(text)
    return text


if __name__ == "__main__":
    print(main())
