"""LAMMPS (soft contacts) against pymunk (rigid) on the same scenes and packings: the vertical
bins 2b = 10 and 16, lid scene, margins 2b, 4 windows a seed.

    python studies/lammps/equivalence.py

LAMMPS: `snakemake results/lammps/fits/w{10,16}_t0_lid_free.nc --cores 1 --configfile
config/lammps.yaml` (seeds 1-2); its group profiles, fits and the simulate benchmarks are
copied here (profiles/, fits/, benchmarks/).  pymunk: the widths campaign
(studies/widths/, seeds 1-8 of the same packings' config), all seeds and, on the very same
packings, seeds 1-2 (refitted from its per-window files here).  Writes equivalence.md: each
quantity with its reported error (LAMMPS: the larger of the bootstrap's and the campaign's
seed-level variance model's, since 2 seeds cannot estimate their own seed scatter) and
z = (LAMMPS - pymunk) / combined error; and figures/u_lammps_pymunk.png.
"""
from __future__ import annotations

import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
import yaml
from chuteflow import errors, fits
from chuteflow.io import open_dataset
from chuteflow.plots.studies import u_side_by_side

HERE = Path(__file__).resolve().parent
WIDTHS = HERE.parent / "widths"
ROOT = HERE.parents[1]
QUANTITIES = ("beta", "delta_10", "u_wall", "u_inf", "momentum_balance")
LABELS = {"beta": "β (d)", "delta_10": "δ₁₀ (d)", "u_wall": "wall slip (V)",
          "u_inf": "U∞ (V)", "momentum_balance": "momentum balance"}


def _lammps(group: str, var_ds, p_fit: dict) -> dict:
    return fits.reported_values(open_dataset(HERE / "profiles" / f"{group}.nc"), p_fit, var_ds,
                                QUANTITIES)


def _pymunk(group: str, seeds, var_ds, p_fit: dict) -> dict:
    full = open_dataset(WIDTHS / "profiles" / f"{group}.nc")
    prof = errors.select_seeds(full, seeds) if seeds is not None else full
    out = fits.reported_values(prof, p_fit, var_ds if seeds else None, QUANTITIES)
    if seeds is not None:
        # the profile's momentum balance is of all its seeds: recompute it for these
        half = errors.half_summary(full, seeds, p_fit,
                                   float(prof.attrs.get("wall_exclusion", 2.0)), var_ds)
        out["momentum_balance"] = (half["momentum_balance"], half["momentum_balance_se"])
    return out


def _cost(group: str) -> str:
    rows = []
    for f in sorted((HERE / "benchmarks").glob(f"{group}_s*.tsv")):
        rows.append(float(list(csv.DictReader(f.open(), delimiter="\t"))[-1]["cpu_time"]))
    return f"{np.mean(rows) / 60:.1f}" if rows else "?"


def main() -> int:
    var_ds = open_dataset(WIDTHS / "seed_variance.nc")
    # today's fit settings (config/config.yaml), the errors from the seed-variance model here
    p_fit = {**yaml.safe_load((ROOT / "config/config.yaml").read_text())["fit"],
             "seed_variance": None}
    head = ("| 2b | quantity | LAMMPS (2 seeds × 4) | pymunk, same packings (seeds 1–2) | z | "
            "pymunk, 8 seeds | z |")
    lines = [head, "|---|---|---|---|---|---|---|"]
    groups = sorted(p.stem for p in (HERE / "fits").glob("w*_t0_lid_free.nc"))
    for g in groups:
        lm, p2, p8 = _lammps(g, var_ds, p_fit), _pymunk(g, [1, 2], var_ds, p_fit), \
            _pymunk(g, None, var_ds, p_fit)
        w = g[1:].split("_")[0]
        for q in QUANTITIES:
            scale = 100.0 if q == "momentum_balance" else 1.0
            (a, ea), (b, eb), (c, ec) = lm[q], p2[q], p8[q]
            z2, z8 = (a - b) / math.hypot(ea, eb), (a - c) / math.hypot(ea, ec)
            unit = " (%)" if q == "momentum_balance" else ""
            lines.append(f"| {w} | {LABELS[q]}{unit} | {scale * a:.3f} ± {scale * ea:.3f} | "
                         f"{scale * b:.3f} ± {scale * eb:.3f} | {z2:+.2f} | "
                         f"{scale * c:.3f} ± {scale * ec:.3f} | {z8:+.2f} |")
    u_side_by_side(groups, [(HERE, "LAMMPS, 2 seeds", "-"), (WIDTHS, "pymunk, 8 seeds", "--")],
                   HERE / "figures" / "u_lammps_pymunk.png",
                   "u(y), soft (LAMMPS) against rigid (pymunk) contacts; bands ±2 s.e.",
                   lambda g: f"LAMMPS {_cost(g)} CPU-min a run")
    text = ("LAMMPS against pymunk, lid scene, margins 2b, 4 windows a seed "
            "(`python studies/lammps/equivalence.py`). Errors: the reported ones (LAMMPS and "
            "pymunk seeds 1–2: the larger of bootstrap and the campaign's seed-level variance "
            "model; pymunk 8 seeds: its own between-seed error).\n\n" + "\n".join(lines) + "\n")
    (HERE / "equivalence.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
