"""The rotation-blocked 2b = 16 bin against the free one, and against the paper's section IV.

    python studies/blocked/compare.py

Reads this study's committed fit and profile (fits/, profiles/: copied from
`results/blocked/` of the run in README.md) and the free bin's of the widths campaign with the
same band position (studies/widths: the band 2b from the ends) and of the margins campaign
(2 x 2b), and writes compare.md: beta, delta_10, the wall slip, U_inf and the momentum
balance, each with its reported error; blocked - free paired by seed against the widths
campaign (the same packings), z = difference / combined error against the margins campaign
(independent packings); the seeds that jammed; the paper's numbers (slip 0.8 blocked against
0.6 free, shear zones of about 5 d either way).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from chuteflow.lab import open_dataset, paper

HERE = Path(__file__).resolve().parent
GROUP = "w16_t0_lid_blocked"
FREE = {"same": HERE.parent / "widths", "2x2b": HERE.parent / "margins"}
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


def paired(fb, ff, q: str) -> tuple[float, float, int]:
    """Mean and standard error of blocked - free over the seeds both have: the two runs of a
    seed start from the same packing (the RNG is seeded by seed and width, and both have the
    band 2b from the ends), so their difference cancels the packing's share of the scatter."""
    sb = dict(zip(fb["seed"].values.tolist(), fb[f"{q}_per_seed"].values))
    sf = dict(zip(ff["seed"].values.tolist(), ff[f"{q}_per_seed"].values))
    d = np.array([sb[s] - sf[s] for s in sorted(set(sb) & set(sf))], float)
    return float(d.mean()), float(d.std(ddof=1) / math.sqrt(len(d))), len(d)


def _seeds(prof) -> str:
    seeds = sorted({int(s) for s in prof["seed"].values})
    return f"{len(seeds)} × {prof.sizes['window'] // len(seeds)}"


def table() -> str:
    fb = open_dataset(HERE / "fits" / f"{GROUP}.nc", stage="fit")
    pb = open_dataset(HERE / "profiles" / f"{GROUP}.nc", stage="profile")
    free = {k: (open_dataset(d / "fits" / "w16_t0_lid_free.nc", stage="fit"),
                open_dataset(d / "profiles" / "w16_t0_lid_free.nc", stage="profile"))
            for k, d in FREE.items()}
    (same_f, same_p), (indep_f, indep_p) = free["same"], free["2x2b"]
    rows = [(f"| 2b = 16 | rotation blocked, band 2b from the ends ({_seeds(pb)}) | free, same "
            f"packings (studies/widths, {_seeds(same_p)}) | blocked − free, paired by seed | z "
            f"| free, band 2 × 2b from the ends (studies/margins, {_seeds(indep_p)}) | z |"),
            "|---|---|---|---|---|---|---|"]
    n_pairs = 0
    for name, q, k in QUANTITIES:
        vb, eb = value(fb, q)
        vs, es = value(same_f, q)
        dm, de, n_pairs = paired(fb, same_f, q)
        vi, ei = value(indep_f, q)
        rows.append(f"| {name} | {vb * k:.3f} ± {eb * k:.3f} | {vs * k:.3f} ± {es * k:.3f} | "
                    f"{dm * k:+.3f} ± {de * k:.3f} | {dm / de:+.1f} | "
                    f"{vi * k:.3f} ± {ei * k:.3f} | {(vb - vi) / math.hypot(eb, ei):+.1f} |")
    excluded = pb.attrs.get("seeds_excluded", "none")
    return ("# The rotation-blocked bin (paper section IV) against the free one\n\n"
            "Made by `python studies/blocked/compare.py` from the committed fits and profiles; "
            "errors are the reported ones (the largest of bootstrap, between-seed and model: "
            "with 6 or more seeds the between-seed error counts). The blocked runs start from "
            "the same packings as the widths campaign's free 2b = 16 runs (band 2b from the "
            f"ends), so that comparison is paired by seed ({n_pairs} seeds: the mean and "
            "standard error of the per-seed differences); the margins campaign's packings are "
            "independent (z = difference / combined error).\n\n" + "\n".join(rows) + "\n\n"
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
