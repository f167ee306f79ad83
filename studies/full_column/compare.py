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
import sys
from pathlib import Path

from chuteflow import lab
from chuteflow.lab import campaign, open_dataset
from chuteflow.lab.scenes import QUANTITIES, compare  # noqa: F401 - this study's table

HERE = Path(__file__).resolve().parent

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
    cfg = campaign.load_config(a.config)
    campaign.collect_runs(a.results, cfg, HERE, pattern="w*_t0_full_free_s*.nc")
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
        campaign.assemble_group(cfg, HERE, g, groups[g], cfg["fit"])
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
        lab.make_figure("fig_column", {"profiles": [str(HERE / "profiles" / f"{g}.nc")] +
                                    [str(lid / "profiles" / f"{lid_group}.nc") for lid in a.lid],
                                    "fits": [str(HERE / "fits" / f"{g}.nc")] +
                                    [str(lid / "fits" / f"{lid_group}.nc") for lid in a.lid]},
                     [str(HERE / "figures" / f"column_{g}.png")], {"dpi": 110})
    (HERE / "compare.md").write_text("".join(text))
    print("".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
