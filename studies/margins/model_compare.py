"""What the stress-based results inherit from the column: eq. 4's alpha and dtau per width,
the dtau laws and every claim-table verdict, from the campaign with margins of 2b
(studies/widths/post/) against margins of 2 x 2b (studies/margins/post/).  Both folders are
made by `snakemake studies/<study>/post/summary.csv --cores 1`; this writes model.md.

    python studies/margins/model_compare.py
"""
import csv
import math
from pathlib import Path

import xarray as xr

HERE = Path(__file__).resolve().parent
BEFORE, AFTER = HERE.parent / "widths" / "post", HERE / "post"


def _z(a, sa, b, sb):
    return (b - a) / math.hypot(sa, sb) if sa > 0 or sb > 0 else math.nan


def _per_width(lines):
    a = xr.open_dataset(BEFORE / "model" / "dtau_laws.nc")
    b = xr.open_dataset(AFTER / "model" / "dtau_laws.nc")
    lines += ["| 2b | σ̄ (ρgd) 2b / 2 × 2b | α, margins 2b | α, 2 × 2b | z | Δτ (ρgd), 2b | Δτ, 2 × 2b | z |",
              "|---|---|---|---|---|---|---|---|"]
    for i in range(a.sizes["scene"]):
        w = float(a.width[i])
        j = next(k for k in range(b.sizes["scene"]) if float(b.width[k]) == w)
        al = [float(x) for x in (a.alpha[i], a.alpha_se[i], b.alpha[j], b.alpha_se[j])]
        dt = [float(x) for x in (a.dtau[i], a.dtau_se[i], b.dtau[j], b.dtau_se[j])]
        lines.append(f"| {w:.0f} | {float(a.sigma_mean[i]):.1f} / {float(b.sigma_mean[j]):.1f} | "
                     f"{al[0]:.3f} ± {al[1]:.3f} | {al[2]:.3f} ± {al[3]:.3f} | {_z(*al):+.1f} | "
                     f"{dt[0]:.3f} ± {dt[1]:.3f} | {dt[2]:.3f} ± {dt[3]:.3f} | {_z(*dt):+.1f} |")
    lines += ["", "The global laws over the widths (one α for all):", "",
              "| law | margins 2b | 2 × 2b |", "|---|---|---|"]
    for law, keys in (("one Δτ for every width", ("const_alpha", "const_dtau", "const_chi2_per_dof")),
                      ("Δτ ∝ σ̄ (κ)", ("prop_alpha", "prop_kappa", "prop_chi2_per_dof"))):
        lines.append(f"| {law} | {_law(a, keys)} | {_law(b, keys)} |")


def _law(d, keys) -> str:
    return (f"α {float(d[keys[0]]):.3f}, {keys[1].split('_')[1]} {float(d[keys[1]]):.4g}, "
            f"χ²/dof {float(d[keys[2]]):.1f}")


def _claims(folder: Path) -> dict:
    with open(folder / "summary.csv") as fh:
        return {r["claim"]: r for r in csv.DictReader(fh)}


def _verdicts(lines):
    a, b = _claims(BEFORE), _claims(AFTER)
    lines += ["", "Every claim whose value or verdict moved (the claims tables `summary.csv`):", "",
              "| claim | margins 2b | 2 × 2b |", "|---|---|---|"]
    for k, ra in a.items():
        if k not in b:
            continue
        va, vb = (f"{r['ours']} ± {r['uncertainty']}: {r['verdict']}" if r["uncertainty"]
                  else f"{r['ours']}: {r['verdict']}" for r in (ra, b[k]))
        if va != vb:
            lines.append(f"| {k} | {va.replace('|', '/')} | {vb.replace('|', '/')} |")


def main():
    pa = xr.open_dataset(BEFORE / "model" / "params.nc")
    pb = xr.open_dataset(AFTER / "model" / "params.nc")
    za = _z(float(pa.alpha), float(pa.alpha_se), float(pb.alpha), float(pb.alpha_se))
    head = ("Made by `python studies/margins/model_compare.py` from `studies/widths/post/` and "
            "`studies/margins/post/` (each `snakemake studies/<study>/post/summary.csv --cores 1`). "
            "Errors are the fits' own; z = (2 × 2b − 2b) / combined error, from independent packings.")
    cal = (f"Calibration at 2b = {float(pa.attrs['calibration_half_width']) * 2:.0f} (eq. 4): "
           f"α {float(pa.alpha):.3f} ± {float(pa.alpha_se):.3f} → {float(pb.alpha):.3f} ± "
           f"{float(pb.alpha_se):.3f} (z {za:+.1f}); "
           f"Δτ {float(pa.dtau):.3f} ± {float(pa.dtau_se):.3f} → {float(pb.dtau):.3f} ± "
           f"{float(pb.dtau_se):.3f} ρgd.")
    lines = ["# What the model inherits from the column (margins 2b against 2 × 2b)", "", head,
             "", cal, "", "α and Δτ fitted per width (eq. 4 at each width's own σ̄):", ""]
    _per_width(lines)
    _verdicts(lines)
    (HERE / "model.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
