"""The experiment's own column against the lid scene: a free-surface column (column: full,
4 Janssen lengths above the band) beside the widths campaign's lid scenes of the same width.

    python studies/full_column/compare.py RESULTS [--lid studies/widths studies/margins]

Collects the finished full-column runs RESULTS/runs/w*_t0_full_free_s*.nc into per-window
files (studies/full_column/windows/, as studies/widths/collect.py does), makes their group
profiles and fits, and writes compare.md: beta, delta_10, u_wall, U_inf, the momentum balance,
the band's budget and sigma_x in the band, full against lid, each with its reported error and
z = difference / combined error; "equal" where |z| <= 2 for every quantity.  A full column of
n seeds takes the seed-level variance model of the campaign for its errors (few seeds), and so
do the band's stresses: their error is that of the seed means, with the lid campaign's
between-seed sd over sqrt(n) where the full column has fewer than 3 seeds (a window-only error
would leave out the realisation).  Each lid set is one table: studies/widths has the band 2b
from the plate, as the full columns have it; studies/margins (the default) 2 x 2b.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "widths"))
import collect  # noqa: E402  (the campaign's collector, same per-window files)
from chuteflow.core.io import open_dataset  # noqa: E402
from chuteflow.figures import stage as figures  # noqa: E402

QUANTITIES = (("beta", "d"), ("delta_10", "d"), ("u_wall", ""), ("u_inf", ""),
              ("momentum_balance", ""))


def band_sigma_x_windows(prof) -> np.ndarray:
    h = prof["h"].values
    inband = (h >= prof.attrs["band_h_lo"]) & (h <= prof.attrs["band_h_hi"])
    return prof["col_sigma_x_window"].values[:, inband].mean(axis=1)


def seed_means(prof, per_window) -> np.ndarray:
    seed = prof["seed"].values
    return np.array([per_window[seed == s].mean() for s in np.unique(seed)])


def seed_level(prof, per_window, ref_sd: float) -> tuple[float, float]:
    """Mean over seeds and its error: the seeds' own scatter from 3 seeds on, else the
    reference campaign's between-seed sd `ref_sd` over sqrt(n seeds)."""
    m = seed_means(prof, per_window)
    sd = float(np.std(m, ddof=1)) if len(m) >= 3 else ref_sd
    return float(np.mean(m)), sd / math.sqrt(len(m))


def compare(full_fit, lid_fit, full_prof, lid_prof, sd_prof=None) -> tuple[str, bool, bool]:
    """The table, whether the kinematics and the balance agree within 2 sigma, and whether the
    band's stresses (the walls' share of its weight, sigma_x in it) do.  Their between-seed
    sd comes from `sd_prof` (a campaign's profile), else from lid_prof's seeds: a reference
    of 2 seeds must name a campaign, since the sd of two means is no estimate."""
    rows = ["| quantity | lid scene | free-surface column | z |", "|---|---|---|---|"]
    equal = True
    stresses_equal = True
    def value(f, q):
        if q == "u_wall":
            return 0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"]))
        return float(f[q])

    for q, _ in QUANTITIES:
        a, ea = value(lid_fit, q), float(lid_fit[q + "_err"])
        b, eb = value(full_fit, q), float(full_fit[q + "_err"])
        z = (b - a) / math.hypot(ea, eb)
        equal &= abs(z) <= 2
        rows.append(f"| {q} | {a:.3f} ± {ea:.3f} | {b:.3f} ± {eb:.3f} | {z:+.2f} |")
    stresses = (("walls carry (of band weight)", lambda p: -p["budget_wall_window"].values,
                 ".3f", ""),
                ("σ_x in the band (ρgd)", band_sigma_x_windows, ".2f", " ({pct:+.1f}%)"))
    for name, per_window, fmt, extra in stresses:
        sd_of = lid_prof if sd_prof is None else sd_prof
        ref_sd = float(np.std(seed_means(sd_of, per_window(sd_of)), ddof=1))
        a, ea = seed_level(lid_prof, per_window(lid_prof), ref_sd)
        b, eb = seed_level(full_prof, per_window(full_prof), ref_sd)
        z = (b - a) / math.hypot(ea, eb)
        stresses_equal &= abs(z) <= 2
        rows.append(f"| {name} | {a:{fmt}} ± {ea:{fmt}} | {b:{fmt}} ± {eb:{fmt}} | {z:+.2f}"
                    f"{extra.format(pct=100 * (b / a - 1))} |")
    return "\n".join(rows) + "\n", equal, stresses_equal


LID_SETS = {"widths": "the band 2b from the plate, as in the full columns",
            "margins": "the band 2 × 2b from plate and lid: the default"}


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("results", type=Path)
    ap.add_argument("--lid", type=Path, nargs="+",
                    default=[HERE.parent / "widths", HERE.parent / "margins"],
                    help="lid-scene studies to compare with; the first one's seed-level "
                         "variance gives the full columns' fit errors")
    ap.add_argument("--config", type=Path, default=Path("config/config.yaml"))
    a = ap.parse_args(argv)
    cfg = collect.load_config(a.config)
    collect.collect_runs(a.results, cfg, HERE, pattern="w*_t0_full_free_s*.nc")
    cfg["fit"]["seed_variance"] = str(a.lid[0] / "seed_variance.nc")
    groups = {}
    for f in sorted((HERE / "windows").glob("*.nc")):
        groups.setdefault(f.stem.rsplit("_s", 1)[0], []).append(f)
    text = ["# The free-surface column against the lid scene\n",
            ("Made by `python studies/full_column/compare.py <results>`; errors are the "
             "reported ones (the full column's from the seed-level variance of "
             f"`{a.lid[0].relative_to(HERE.parent.parent)}` where it has few seeds; the "
             "band's stresses from seed means, as the module says); z = (full − lid) / "
             "combined error.\n")]
    for g, _files in sorted(groups.items()):
        collect.assemble_group(cfg, HERE, g, groups[g], cfg["fit"])
        lid_group = g.replace("_full_", "_lid_")
        full_fit = open_dataset(HERE / "fits" / f"{g}.nc")
        full_prof = open_dataset(HERE / "profiles" / f"{g}.nc")
        n = int(full_fit.attrs["n_seeds"])
        text.append(f"\n## 2b = {full_fit.attrs['width']:g}: {n} seed(s) of the full column\n")
        for lid in a.lid:
            lid_fit = open_dataset(lid / "fits" / f"{lid_group}.nc")
            lid_prof = open_dataset(lid / "profiles" / f"{lid_group}.nc")
            table, equal, stresses_equal = compare(full_fit, lid_fit, full_prof, lid_prof)
            kin = ("β, δ₁₀, u_wall, U∞ and the balance agree within 2σ" if equal else
                   "β, δ₁₀, u_wall, U∞ or the balance differ (|z| > 2 above)")
            st = ("the band's stresses agree within 2σ" if stresses_equal else
                  "the band's stresses differ (|z| > 2 above)")
            text.append(f"\n### Against `studies/{lid.name}` ({LID_SETS.get(lid.name, '')}; "
                        f"{lid_fit.attrs['n_seeds']} seeds)\n\n{table}\nVerdict: {kin}; {st}"
                        f"{' — one seed only: not a verdict yet' if n < 2 else ''}.\n")
        (HERE / "figures").mkdir(exist_ok=True)
        figures.make("fig_column", {"profiles": [str(HERE / "profiles" / f"{g}.nc")] +
                                    [str(lid / "profiles" / f"{lid_group}.nc") for lid in a.lid],
                                    "fits": [str(HERE / "fits" / f"{g}.nc")] +
                                    [str(lid / "fits" / f"{lid_group}.nc") for lid in a.lid]},
                     [str(HERE / "figures" / f"column_{g}.png")], {"dpi": 110})
    (HERE / "compare.md").write_text("".join(text))
    print("".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
