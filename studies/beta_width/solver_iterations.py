"""Solver-iteration convergence of one scene: for each iteration count,
coarse-grain its DEM runs (seeds of one scene) with the current code and report the momentum
balance, β and the layer widths, the wall slip, and the column-wide and local stress
fluctuations, as a markdown table.

    python studies/beta_width/solver_iterations.py \\
        --set 20=results/runs/w44_t0_lid_free_s1.nc,results/runs/w44_t0_lid_free_s2.nc \\
        --set 80=results/tradeoff/runs/iter_80_w44_s1.nc,results/tradeoff/runs/iter_80_w44_s2.nc \\
        [--out studies/beta_width/iterations_w44.md]

Runs of one set must be seeds of the same scene; sets should share seeds (same packings),
so that differences are the solver's, not the packings'. Reads runs; writes only --out.
"""
import argparse
import datetime
import os
import sys
from pathlib import Path

import numpy as np
import yaml
from chuteflow import lab
from chuteflow.lab.campaign import ProfileError

ROOT = Path(__file__).resolve().parents[2]


def analyse(paths: list[str], cfg: dict) -> dict:
    try:
        with open(os.devnull, "w") as quiet:
            ds, attrs = lab.profile_of_runs(paths, cfg["profile"], log=quiet, stage=None)
    except ProfileError:
        return {"seeds": 0, "unsteady": len(paths)}
    b = float(ds.attrs["half_width"])
    core = np.abs(ds["y"].values) <= b - 1.0   # one diameter off the wall rods
    col = ds["tau_fluct_column_std"].values
    loc = ds["tau_fluct_local_std"].values
    r = lab.fit_profile(ds, cfg["fit"])
    return {"seeds": len(attrs), "unsteady": len(paths) - len(attrs),
            "windows": int(ds.sizes.get("window", 0)),
            "balance": float(ds["momentum_balance"]), "balance_se": float(ds["momentum_balance_se"]),
            "beta": r["beta"], "beta_se": r["beta_se"],
            "u_wall": 0.5 * (r["u_wall_lower"] + r["u_wall_upper"]),
            "delta_10": r["delta_10"], "delta_10_se": r["delta_10_se"],
            "col_std": float(np.mean(col[-1][core])), "loc_std": float(np.mean(loc[-1][core])),
            "loc_std_small": float(np.mean(loc[0][core])),
            "cells": (float(ds["cell_size"].values[0]), float(ds["cell_size"].values[-1]))}


def table(results: dict[int, dict], paths: dict[int, list[str]]) -> str:
    cells = next(iter(r["cells"] for r in results.values() if r.get("seeds")), (1.5, 6.0))
    head = ("| iterations | seeds × windows | momentum balance | β (d) | δ₁₀ (d) | u_wall | "
            f"column-wide std ({cells[1]:g}-d cells) | local std ({cells[1]:g}-d) | "
            f"local std ({cells[0]:g}-d) |")
    out = [head, "|---|---|---|---|---|---|---|---|---|"]
    for it, r in sorted(results.items()):
        if not r.get("seeds"):
            out.append(f"| {it} | no steady run ({r['unsteady']} unsteady) | | | | | | | |")
            continue
        out.append(f"| {it} | {r['seeds']} × {r['windows'] // max(1, r['seeds'])} | "
                   f"{r['balance']:+.3f} ± {r['balance_se']:.3f} | {r['beta']:.2f} ± "
                   f"{r['beta_se']:.2f} | {r['delta_10']:.2f} ± {r['delta_10_se']:.2f} | "
                   f"{r['u_wall']:.3f} | {r['col_std']:.2f} | {r['loc_std']:.2f} | "
                   f"{r['loc_std_small']:.2f} |")
    runs = "; ".join(f"{it}: {', '.join(Path(p).name for p in ps)}" for it, ps in sorted(paths.items()))
    return (f"Made {datetime.date.today().isoformat()} by `python studies/beta_width/"
            f"solver_iterations.py {' '.join(sys.argv[1:])}` (runs: {runs}). Fluctuations "
            "in units of ρgd, the mean over the bin core (|y| ≤ b − 1); momentum balance ± its "
            "seed-level standard error; β and δ₁₀ with the fit stage's bootstrap.\n\n"
            + "\n".join(out) + "\n")


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--set", action="append", required=True, metavar="ITER=RUN,RUN",
                    help="an iteration count and its runs (comma-separated)")
    ap.add_argument("--configfile", default=str(ROOT / "config" / "config.yaml"))
    ap.add_argument("--out")
    a = ap.parse_args(argv)
    cfg = yaml.safe_load(Path(a.configfile).read_text())
    paths = {}
    for s in a.set:
        it, _, files = s.partition("=")
        if not (it.isdigit() and files):
            ap.error(f"--set {s!r}: expected ITERATIONS=RUN[,RUN...]")
        paths[int(it)] = files.split(",")
        for f in paths[int(it)]:
            if not Path(f).exists():
                ap.error(f"--set {s!r}: {f} does not exist")
    text = table({it: analyse(ps, cfg) for it, ps in paths.items()}, paths)
    print(text, end="")
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
