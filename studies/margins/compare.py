"""The band 2 x 2b from plate and lid (this study) against 2b (the widths campaign before it).

    python studies/margins/compare.py

Reads the two studies' committed fits and profiles (studies/margins/{fits,profiles} made by
`python studies/widths/collect.py RESULTS --overlay config/widths.yaml
studies/margins/overlay.yaml --out studies/margins`; studies/widths/{fits,profiles}) and
writes compare.md (per width: beta, delta_10, wall slip, U_inf, the core momentum balance,
the walls' share of the band's weight and the band's sigma_x change from its lower to its
upper cut, each with its reported error, and z = (2 x 2b - 2b) / combined error; the two
campaigns use independent packings, so the errors add) and figures/u_before_after.png (u(y)
of both, per width).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
from chuteflow.io import open_dataset
from chuteflow.plots.studies import u_side_by_side

HERE = Path(__file__).resolve().parent
BEFORE = HERE.parent / "widths"

# (label, value, error) from a fit file; the balance and the budget in percent
QUANTITIES = (
    ("β (d)", lambda f: (float(f["beta"]), float(f["beta_err"]))),
    ("δ₁₀ (d)", lambda f: (float(f["delta_10"]), float(f["delta_10_err"]))),
    ("wall slip u_wall (V)", lambda f: (0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"])),
                                        float(f["u_wall_err"]))),
    ("U∞ (V)", lambda f: (float(f["u_inf"]), float(f["u_inf_err"]))),
    ("momentum balance (%)", lambda f: (100 * float(f["momentum_balance"]),
                                        100 * float(f["momentum_balance_err"]))),
    ("walls carry (of the band's weight)", lambda f: (-float(f["budget_wall"]),
                                                      float(f["budget_wall_se"]))),
    ("σ_x lower / upper cut − 1 (%)", lambda f: (100 * float(f["band_sigma_x_change"]),
                                                 100 * float(f["band_sigma_x_change_se"]))),
)


def _groups(study: Path) -> dict[str, Path]:
    return {p.stem: p for p in sorted((study / "fits").glob("w*_t0_lid_free.nc"))}


def table(after: dict, before: dict) -> str:
    head = ("| 2b | seeds × windows (2 × 2b / 2b) | quantity | band 2 × 2b from the ends | "
            "band 2b from the ends | z |")
    rows = [head, "|---|---|---|---|---|---|"]
    for g in sorted(after, key=lambda s: int(s[1:].split("_")[0])):
        if g not in before:
            continue
        fa, fb = open_dataset(after[g]), open_dataset(before[g])
        pa = open_dataset(HERE / "profiles" / f"{g}.nc")
        pb = open_dataset(BEFORE / "profiles" / f"{g}.nc")
        n = (f"{len(set(pa['seed'].values))} × {pa.sizes['window'] // len(set(pa['seed'].values))}"
             f" / {len(set(pb['seed'].values))} × "
             f"{pb.sizes['window'] // len(set(pb['seed'].values))}")
        for label, get in QUANTITIES:
            (va, ea), (vb, eb) = get(fa), get(fb)
            z = (va - vb) / math.hypot(ea, eb) if ea > 0 and eb > 0 else math.nan
            rows.append(f"| {2 * float(fa.attrs.get('half_width', pa.attrs['half_width'])):g} | "
                        f"{n} | {label} | {va:.3f} ± {ea:.3f} | {vb:.3f} ± {eb:.3f} | "
                        f"{z:+.2f} |")
            n = ""
    return "\n".join(rows) + "\n"


def figure(groups: list[str], out: Path) -> None:
    u_side_by_side(groups, [(HERE, "band 2 × 2b from the ends", "-"),
                            (BEFORE, "band 2b from the ends", "--")], out,
                   "Velocity profiles u(y) across the bin (bands: ±2 s.e. of windows and seeds)")


def main() -> int:
    after, before = _groups(HERE), _groups(BEFORE)
    common = [g for g in sorted(after, key=lambda s: int(s[1:].split("_")[0])) if g in before]
    if not common:
        print("no width in both studies yet", file=sys.stderr)
        return 1
    text = ("The band 2 × 2b from plate and lid against 2b (the widths campaign), from the "
            "two studies' committed fits (`python studies/margins/compare.py`). Errors are "
            "the fits' reported errors (the largest of bootstrap, between-seed and model); z "
            "= (2 × 2b − 2b) / combined error, independent packings.\n\n"
            + table(after, before))
    (HERE / "compare.md").write_text(text)
    figure(common, HERE / "figures" / "u_before_after.png")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
