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

The LAMMPS preset at today's default margins (2 x 2b) against the margins campaign, whose
seeds 1-2 are the very same packings (studies/lammps/preset/):

    python studies/lammps/equivalence.py --lammps studies/lammps/preset \
        --pymunk studies/margins --margins "2 × 2b"
"""
from __future__ import annotations

import argparse
import csv
import math
import shlex
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
import yaml
from chuteflow import lab
from chuteflow.lab import campaign as errors
from chuteflow.lab import open_dataset, u_side_by_side

HERE = Path(__file__).resolve().parent
WIDTHS = HERE.parent / "widths"
ROOT = HERE.parents[1]
QUANTITIES = ("beta", "delta_10", "u_wall", "u_inf", "momentum_balance")
LABELS = {"beta": "β (d)", "delta_10": "δ₁₀ (d)", "u_wall": "wall slip (V)",
          "u_inf": "U∞ (V)", "momentum_balance": "momentum balance"}


def _lammps(folder: Path, group: str, var_ds, p_fit: dict) -> tuple[dict, int]:
    """A LAMMPS group's reported values and its number of seeds."""
    prof = open_dataset(folder / "profiles" / f"{group}.nc")
    return (lab.reported_values(prof, p_fit, var_ds, QUANTITIES),
            len(np.unique(prof["seed"].values)))


def label(q: str) -> str:
    return LABELS[q] + (" (%)" if q == "momentum_balance" else "")


def cell(q: str, value: tuple) -> str:
    """`value ± error` of a quantity as the tables print it (the balance in %)."""
    scale = 100.0 if q == "momentum_balance" else 1.0
    return f"{scale * value[0]:.3f} ± {scale * value[1]:.3f}"


def z(a: tuple, b: tuple) -> float:
    """(a − b) / combined error of two (value, error) pairs."""
    return (a[0] - b[0]) / math.hypot(a[1], b[1])


def _pymunk(folder: Path, group: str, seeds, var_ds, p_fit: dict) -> tuple[dict, int]:
    """The reference's reported values (of `seeds`, or all) and its number of seeds."""
    full = open_dataset(folder / "profiles" / f"{group}.nc")
    prof = errors.select_seeds(full, seeds) if seeds is not None else full
    out = lab.reported_values(prof, p_fit, var_ds if seeds else None, QUANTITIES)
    if seeds is not None:
        # the profile's momentum balance is of all its seeds: recompute it for these
        half = errors.half_summary(full, seeds, p_fit,
                                   float(prof.attrs.get("wall_exclusion", 2.0)), var_ds)
        out["momentum_balance"] = (half["momentum_balance"], half["momentum_balance_se"])
    return out, len(np.unique(full["seed"].values))


def _cost(folder: Path, group: str) -> str:
    """Mean CPU minutes a run: the simulate benchmarks copied to benchmarks/, else runs.csv's
    stepping time (one rank: its CPU), else the cost collect.py stored with each run's windows."""
    rows = [float(list(csv.DictReader(f.open(), delimiter="\t"))[-1]["cpu_time"])
            for f in sorted((folder / "benchmarks").glob(f"{group}_s*.tsv"))]
    if not rows and (folder / "runs.csv").exists():   # the whole run's, over resumes
        rows = [float(r["stepping_s"]) for r in csv.DictReader((folder / "runs.csv").open())
                if r["scene"].rsplit("_s", 1)[0] == group]
    if not rows:
        rows = [float(open_dataset(f).attrs.get("cost_benchmark_cpu_time", np.nan))
                for f in sorted((folder / "windows").glob(f"{group}_s*.nc"))]
    return f"{np.nanmean(rows) / 60:.1f}" if rows else "?"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lammps", type=Path, default=HERE,
                    help="LAMMPS study folder (profiles/, fits/); writes equivalence.md there")
    ap.add_argument("--pymunk", type=Path, default=WIDTHS,
                    help="pymunk campaign on the same packings (profiles/, seed_variance.nc)")
    ap.add_argument("--margins", default="2b", help="the band's distance from plate and lid")
    a = ap.parse_args(argv)
    var_ds = open_dataset(a.pymunk / "seed_variance.nc")
    # today's fit settings (config/config.yaml), the errors from the seed-variance model here
    p_fit = {**yaml.safe_load((ROOT / "config/config.yaml").read_text())["fit"],
             "seed_variance": None}
    groups = sorted(p.stem for p in (a.lammps / "fits").glob("w*_t0_lid_free.nc"))
    rows, n_ref, n_lm = [], set(), set()
    for g in groups:
        lm, n = _lammps(a.lammps, g, var_ds, p_fit)
        n_lm.add(n)
        (p2, _), (p8, n) = (_pymunk(a.pymunk, g, [1, 2], var_ds, p_fit),
                            _pymunk(a.pymunk, g, None, var_ds, p_fit))
        n_ref.add(n)
        w = g[1:].split("_")[0]
        for q in QUANTITIES:
            rows.append(f"| {w} | {label(q)} | {cell(q, lm[q])} | {cell(q, p2[q])} | "
                        f"{z(lm[q], p2[q]):+.2f} | {cell(q, p8[q])} | {z(lm[q], p8[q]):+.2f} |")
    ref = (f"{n_ref.pop()} seeds" if len(n_ref) == 1
           else f"all seeds ({min(n_ref)}–{max(n_ref)})")
    lm_seeds = "/".join(str(n) for n in sorted(n_lm))
    head = (f"| 2b | quantity | LAMMPS ({lm_seeds} seeds × 4) | pymunk, same packings "
            f"(seeds 1–2) | z | pymunk, {ref} | z |")
    lines = [head, "|---|---|---|---|---|---|---|", *rows]
    u_side_by_side(groups, [(a.lammps, f"LAMMPS, {lm_seeds} seeds", "-"),
                            (a.pymunk, f"pymunk, {ref}", "--")],
                   a.lammps / "figures" / "u_lammps_pymunk.png",
                   "u(y), soft (LAMMPS) against rigid (pymunk) contacts; bands ±2 s.e.",
                   lambda g: f"LAMMPS {_cost(a.lammps, g)} CPU-min a run")
    given = sys.argv[1:] if argv is None else list(argv)
    cmd = " ".join(["python studies/lammps/equivalence.py", *map(shlex.quote, given)])
    text = (f"LAMMPS against pymunk, lid scene, margins {a.margins}, 4 windows a seed "
            f"(`{cmd}`). Errors: the reported ones (LAMMPS and "
            "pymunk seeds 1–2: the larger of bootstrap and the campaign's seed-level variance "
            f"model; pymunk {ref}: its own between-seed error).\n\n" + "\n".join(lines) + "\n")
    (a.lammps / "equivalence.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
