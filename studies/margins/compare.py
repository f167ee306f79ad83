"""The band 2 x 2b from plate and lid (this study) against 2b (the widths campaign before it).

    python studies/margins/compare.py [--after DIR --before DIR --labels A B --out DIR]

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
from chuteflow.lab import open_dataset, u_side_by_side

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
    ("walls carry (of the band's weight)", lambda f: (-float(f["budget_wall"]), float(
        f["budget_wall_err"] if "budget_wall_err" in f else f["budget_wall_se"]))),
    ("σ_x lower / upper cut − 1 (%)", lambda f: (100 * float(f["band_sigma_x_change"]),
                                                 100 * float(f["band_sigma_x_change_se"]))),
)


def _groups(study: Path) -> dict[str, Path]:
    return {p.stem: p for p in sorted((study / "fits").glob("w*_t0_lid_free.nc"))}


def table(after: dict, before: dict, after_dir: Path = HERE, before_dir: Path = BEFORE,
          labels=("2 × 2b", "2b")) -> str:
    head = (f"| 2b | seeds × windows ({labels[0]} / {labels[1]}) | quantity | band {labels[0]} "
            f"from the ends | band {labels[1]} from the ends | z |")
    rows = [head, "|---|---|---|---|---|---|"]
    for g in sorted(after, key=lambda s: int(s[1:].split("_")[0])):
        if g not in before:
            continue
        fa, fb = open_dataset(after[g]), open_dataset(before[g])
        pa = open_dataset(after_dir / "profiles" / f"{g}.nc")
        pb = open_dataset(before_dir / "profiles" / f"{g}.nc")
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


def figure(groups: list[str], out: Path, after_dir: Path = HERE, before_dir: Path = BEFORE,
           labels=("2 × 2b", "2b")) -> None:
    u_side_by_side(groups, [(after_dir, f"band {labels[0]} from the ends", "-"),
                            (before_dir, f"band {labels[1]} from the ends", "--")], out,
                   "Velocity profiles u(y) across the bin (bands: ±2 s.e. of windows and seeds)")


def main(argv=None) -> int:
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--after", type=Path, default=HERE)
    ap.add_argument("--before", type=Path, default=BEFORE)
    ap.add_argument("--labels", nargs=2, default=["2 × 2b", "2b"])
    ap.add_argument("--out", type=Path, default=HERE)
    a = ap.parse_args(argv)
    a.after, a.before, a.out = a.after.resolve(), a.before.resolve(), a.out.resolve()
    after, before = _groups(a.after), _groups(a.before)
    common = [g for g in sorted(after, key=lambda s: int(s[1:].split("_")[0])) if g in before]
    if not common:
        print("no width in both studies yet", file=sys.stderr)
        return 1
    la, lb = a.labels
    text = (f"The band {la} from plate and lid against {lb}, from the two studies' committed "
            f"fits (`python studies/margins/compare.py`{'' if a.after == HERE else ' --after ' + str(a.after.relative_to(HERE.parents[1]))}"
            f"{'' if a.before == BEFORE else ' --before ' + str(a.before.relative_to(HERE.parents[1]))}). "
            "Errors are the fits' reported errors (the largest of bootstrap, between-seed and "
            f"model); z = ({la} − {lb}) / combined error, independent packings.\n\n"
            + table(after, before, a.after, a.before, (la, lb)))
    (a.out / "compare.md").write_text(text)
    (a.out / "figures").mkdir(exist_ok=True)
    figure(common, a.out / "figures" / "u_before_after.png", a.after, a.before, (la, lb))
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
