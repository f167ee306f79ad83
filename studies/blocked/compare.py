"""The rotation-blocked 2b = 16 bin against the free one, and against the paper's section IV.

    python studies/blocked/compare.py

Reads this study's committed fit and profile (fits/, profiles/: copied from
`results/blocked/` of the run in README.md) and the free bin's of the widths campaign with the
same band position (studies/widths: the band 2b from the ends) and of the margins campaign
(2 x 2b), and writes compare.md: beta, delta_10, the wall slip, U_inf and the momentum
balance, each with its reported error, z = (blocked - free) / combined error (independent
packings), the seeds that jammed, and the paper's numbers (slip 0.8 blocked against 0.6
free, shear zones of about 5 d either way).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

from chuteflow import paper
from chuteflow.io import open_dataset

HERE = Path(__file__).resolve().parent
GROUP = "w16_t0_lid_blocked"
FREE = {"free, band 2b from the ends (studies/widths)": HERE.parent / "widths",
        "free, band 2 × 2b from the ends (studies/margins)": HERE.parent / "margins"}
QUANTITIES = (
    ("β (d)", "beta", 1.0),
    ("δ₁₀ (d)", "delta_10", 1.0),
    ("wall slip u_wall (V)", "u_wall", 1.0),
    ("U∞ (V)", "u_inf", 1.0),
    ("momentum balance (%)", "momentum_balance", 100.0),
)


def value(f, q: str) -> tuple[float, float]:
    v = (0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"])) if q == "u_wall"
         else float(f[q]))
    return v, float(f[f"{q}_err"])


def _seeds(prof) -> str:
    seeds = sorted(set(int(s) for s in prof["seed"].values))
    return f"{len(seeds)} × {prof.sizes['window'] // len(seeds)}"


def table() -> str:
    fb = open_dataset(HERE / "fits" / f"{GROUP}.nc", stage="fit")
    pb = open_dataset(HERE / "profiles" / f"{GROUP}.nc", stage="profile")
    frees = {lab: (open_dataset(d / "fits" / "w16_t0_lid_free.nc", stage="fit"),
                   open_dataset(d / "profiles" / "w16_t0_lid_free.nc", stage="profile"))
             for lab, d in FREE.items()}
    labs = list(frees)
    rows = [f"| 2b = 16 | rotation blocked, band 2b from the ends ({_seeds(pb)}) | "
            + " | ".join(f"{lab} ({_seeds(p)}) | z" for lab, (_, p) in frees.items()) + " |",
            "|---|---|" + "---|---|" * len(labs)]
    for name, q, scale in QUANTITIES:
        vb, eb = value(fb, q)
        cells = [f"{vb * scale:.3f} ± {eb * scale:.3f}"]
        for lab in labs:
            vf, ef = value(frees[lab][0], q)
            z = (vb - vf) / math.hypot(eb, ef)
            cells += [f"{vf * scale:.3f} ± {ef * scale:.3f}", f"{z:+.1f}"]
        rows.append(f"| {name} | " + " | ".join(cells) + " |")
    excluded = pb.attrs.get("seeds_excluded", "none")
    return ("# The rotation-blocked bin (paper section IV) against the free one\n\n"
            "Made by `python studies/blocked/compare.py` from the committed fits and profiles; "
            "errors are the reported ones (the largest of bootstrap, between-seed and model: "
            "with 6 or more seeds the between-seed error counts); z = (blocked − free) / "
            "combined error, independent packings.\n\n" + "\n".join(rows) + "\n\n"
            f"Runs left out of the blocked profile (the column arched): {excluded}.\n\n"
            f"The paper (section IV, its MD): with rotation blocked the wall slip is "
            f"≈ {paper.SLIP_BLOCKED:g} instead of ≈ {paper.SLIP_FREE:g}, and shear zones of "
            f"≈ {paper.BETA:g} d are still observed.\n")


def main() -> int:
    text = table()
    (HERE / "compare.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
