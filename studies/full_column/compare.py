"""The experiment's own column against the lid scene: a free-surface column (column: full,
4 Janssen lengths above the band) beside the widths campaign's lid scenes of the same width.

    python studies/full_column/compare.py RESULTS [--lid studies/widths]

Collects the finished full-column runs RESULTS/runs/w*_t0_full_free_s*.nc into per-window
files (studies/full_column/windows/, as studies/widths/collect.py does), makes their group
profiles and fits, and writes compare.md: beta, delta_10, u_wall, U_inf, the momentum balance,
the band's budget and sigma_x in the band, full against lid, each with its reported error and
z = difference / combined error; "equal" where |z| <= 2 for every quantity.  A full column of
n seeds takes the seed-level variance model of the campaign for its errors (few seeds).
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
from chuteflow import figures  # noqa: E402
from chuteflow.io import open_dataset  # noqa: E402

QUANTITIES = (("beta", "d"), ("delta_10", "d"), ("u_wall", ""), ("u_inf", ""),
              ("momentum_balance", ""))


def band_sigma_x(prof) -> tuple[float, float]:
    h = prof["h"].values
    inband = (h >= prof.attrs["band_h_lo"]) & (h <= prof.attrs["band_h_hi"])
    v = prof["col_sigma_x_window"].values[:, inband].mean(axis=1)
    return float(np.mean(v)), float(np.std(v, ddof=1) / math.sqrt(len(v)))


def compare(full_fit, lid_fit, full_prof, lid_prof) -> tuple[str, bool, bool]:
    """The table, whether the kinematics and the balance agree within 2 sigma, and whether the
    band's stresses (the walls' share of its weight, sigma_x in it) do."""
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
    for name, get in (("walls carry (of band weight)",
                       lambda f: (-float(f["budget_wall"]), float(f["budget_wall_se"]))),):
        (a, ea), (b, eb) = get(lid_fit), get(full_fit)
        z = (b - a) / math.hypot(ea, eb)
        stresses_equal &= abs(z) <= 2
        rows.append(f"| {name} | {a:.3f} ± {ea:.3f} | {b:.3f} ± {eb:.3f} | {z:+.2f} |")
    (a, ea), (b, eb) = band_sigma_x(lid_prof), band_sigma_x(full_prof)
    z = (b - a) / math.hypot(ea, eb)
    stresses_equal &= abs(z) <= 2
    rows.append(f"| σ_x in the band (ρgd) | {a:.2f} ± {ea:.2f} | {b:.2f} ± {eb:.2f} | "
                f"{z:+.2f} ({100 * (b / a - 1):+.1f}%) |")
    return "\n".join(rows) + "\n", equal, stresses_equal


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("results", type=Path)
    ap.add_argument("--lid", type=Path, default=HERE.parent / "widths")
    ap.add_argument("--config", type=Path, default=Path("config/config.yaml"))
    a = ap.parse_args(argv)
    cfg = collect.load_config(a.config)
    collect.collect_runs(a.results, cfg, HERE, pattern="w*_t0_full_free_s*.nc")
    cfg["fit"]["seed_variance"] = str(a.lid / "seed_variance.nc")
    groups = {}
    for f in sorted((HERE / "windows").glob("*.nc")):
        groups.setdefault(f.stem.rsplit("_s", 1)[0], []).append(f)
    text = ["# The free-surface column against the lid scene\n",
            ("Made by `python studies/full_column/compare.py <results>`; errors are the "
            "reported ones (the full column's from the campaign's seed-level variance where "
            "it has few seeds); z = (full − lid) / combined error.\n")]
    for g, _files in sorted(groups.items()):
        collect.assemble_group(cfg, HERE, g, groups[g], cfg["fit"])
        lid_group = g.replace("_full_", "_lid_")
        full_fit = open_dataset(HERE / "fits" / f"{g}.nc")
        full_prof = open_dataset(HERE / "profiles" / f"{g}.nc")
        lid_fit = open_dataset(a.lid / "fits" / f"{lid_group}.nc")
        lid_prof = open_dataset(a.lid / "profiles" / f"{lid_group}.nc")
        table, equal, stresses_equal = compare(full_fit, lid_fit, full_prof, lid_prof)
        n = int(full_fit.attrs["n_seeds"])
        kin = ("β, δ₁₀, u_wall, U∞ and the balance agree within 2σ" if equal else
               "β, δ₁₀, u_wall, U∞ or the balance differ (|z| > 2 above)")
        st = ("the band's stresses agree within 2σ" if stresses_equal else
              "the band's stresses differ (|z| > 2 above; with one seed their errors are the "
              "windows' only)" if n < 2 else "the band's stresses differ (|z| > 2 above)")
        text.append(f"\n## 2b = {full_fit.attrs['width']:g}: {n} seed(s) of the full column "
                    f"against {lid_fit.attrs['n_seeds']} of the lid scene\n\n{table}\n"
                    f"Verdict: {kin}; {st}"
                    f"{' — one seed only: not a verdict yet' if n < 2 else ''}.\n")
        (HERE / "figures").mkdir(exist_ok=True)
        figures.make("fig_column", {"profiles": [str(HERE / "profiles" / f"{g}.nc"),
                                                 str(a.lid / "profiles" / f"{lid_group}.nc")]},
                     [str(HERE / "figures" / f"column_{g}.png")], {"dpi": 110})
    (HERE / "compare.md").write_text("".join(text))
    print("".join(text))
    return 0


if __name__ == "__main__":
    sys.exit(main())
