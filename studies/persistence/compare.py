"""Chipmunk's contact persistence 3 (its default, the project's until 2026-12-15) against 1
(now), on the same packings: the widths campaign's scenes at 2b = 10 (seeds 1-4) and 16 (1-8).

    python studies/persistence/compare.py RESULTS

RESULTS holds the persistence-3 runs (`snakemake ... --configfile config/widths.yaml
studies/persistence/overlay.yaml`, in a worktree at the campaign's commit).  Their per-window
files go to studies/persistence/windows/ (as studies/widths/collect.py does); compare.md puts
beta, delta_10, the wall slip, the momentum balance and the band's budget of both settings side
by side, each from seeds 1-4 with the larger of the bootstrap's and the seed-variance model's
error, and z = (3 - 1) / combined error.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from chuteflow import lab
from chuteflow.lab import campaign, open_dataset
from chuteflow.lab import campaign as errors

HERE = Path(__file__).resolve().parent


def summary(prof, seeds, p_fit, var_ds) -> dict:
    sub = errors.select_seeds(prof, seeds)
    res = errors.half_summary(prof, seeds, p_fit, float(prof.attrs.get("wall_exclusion", 2.0)),
                              var_ds)
    r = lab.fit_profile(sub, p_fit)
    res["u_wall"] = 0.5 * (r["u_wall_lower"] + r["u_wall_upper"])
    res["u_wall_se"] = 0.5 * math.hypot(r["u_wall_lower_se"], r["u_wall_upper_se"])
    bw = -sub["budget_wall_window"].values
    seed_means = [bw[sub["seed"].values == s].mean() for s in seeds]
    res["walls_carry"] = float(np.mean(bw))
    res["walls_carry_se"] = float(np.std(seed_means, ddof=1) / math.sqrt(len(seeds)))
    return res


def main(argv=None):
    results = Path(argv[0] if argv else sys.argv[1])
    root = HERE.parent.parent
    cfg = campaign.load_config(root / "config/config.yaml", root / "config/widths.yaml",
                              HERE / "overlay.yaml")
    campaign.collect_runs(results, cfg, HERE)
    groups = {}
    for f in sorted((HERE / "windows").glob("*.nc")):
        groups.setdefault(f.stem.rsplit("_s", 1)[0], []).append(f)
    var_ds = open_dataset(HERE.parent / "widths" / "seed_variance.nc")
    p_fit = {**cfg["fit"], "seed_variance": None}
    rows = ["| 2b | seeds | quantity | persistence 1 (now) | persistence 3 (before) | z |",
            "|---|---|---|---|---|---|"]
    for g, files in sorted(groups.items()):
        if len(files) < 2:
            continue
        pp, _, seeds = campaign.assemble_group(cfg, HERE, g, files, p_fit)
        p3 = summary(open_dataset(pp), seeds, p_fit, var_ds)
        p1 = summary(open_dataset(HERE.parent / "widths" / "profiles" / f"{g}.nc"), seeds,
                     p_fit, var_ds)
        w = float(open_dataset(pp).attrs["width"])
        for q, scale, fmt in (("beta", 1, ".2f"), ("delta_10", 1, ".2f"), ("u_wall", 1, ".3f"),
                              ("momentum_balance", 100, "+.1f"), ("walls_carry", 1, ".3f")):
            a, ea, b, eb = p1[q], p1[q + "_se"], p3[q], p3[q + "_se"]
            z = (b - a) / math.hypot(ea, eb)
            rows.append(f"| {w:g} | {len(seeds)} | {q}{' (%)' if scale == 100 else ''} | "
                        f"{a * scale:{fmt}} ± {ea * scale:.2f} | {b * scale:{fmt}} ± "
                        f"{eb * scale:.2f} | {z:+.2f} |")
    text = ("# Contact persistence 3 against 1 (same packings and seeds, 4 windows each)\n\n"
            "Made by `python studies/persistence/compare.py <persistence-3 results>`; errors: "
            "the larger of the two-level bootstrap's and the campaign's seed-variance model's "
            "(momentum balance: between seeds); walls carry = −(wall force)/(band weight) from "
            "the band's force budget (with persistence 3 the recorded forces include impulses "
            "that were never applied, so this budget does not close exactly).\n\n"
            + "\n".join(rows) + "\n")
    (HERE / "compare.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
