"""The periodic column against the lid scene (studies/periodic/README.md): per width, beta,
delta_10, wall slip, plug velocity, the walls' stress ratio and the core's sigma_x, sigma_y
against the widths campaign (studies/margins), with a joint chi2 per width as the rule
that allows for chance, and the cost per d of travel beside the pymunk and LAMMPS lid
scenes.

    python studies/periodic/compare.py [--runs studies/periodic/runs]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np
import xarray as xr
from chuteflow.lab import periodic
from scipy import stats

HERE = Path(__file__).parent
ROOT = HERE.parent.parent
CAMPAIGN = ROOT / "studies" / "margins"
FULL = ROOT / "studies" / "full_column"      # the free-surface column (2b = 28, 44)
LAMMPS_LID = ROOT / "studies" / "lammps" / "preset" / "runs.csv"
P_CHANCE = 0.01     # a width whose joint chi2 is this improbable by chance differs


def lid_values(width: float, folder: Path = CAMPAIGN, column: str = "lid") -> dict:
    """A study's reported values (fits) and the core's stresses (profile) at one width (the
    widths campaign's lid scene by default), the stresses converted to rho_s g d (the
    profile's unit is rho g d, rho its bulk density)."""
    name = f"w{width:g}_t0_{column}_free.nc"
    f = xr.open_dataset(folder / "fits" / name, engine="netcdf4")
    p = xr.open_dataset(folder / "profiles" / name, engine="netcdf4")
    rho = float(p.attrs["rho_bulk_sim"])
    b = float(p.attrs["half_width"])
    core = np.abs(p["y"].values) < 0.5 * b
    out = {"beta": (float(f["beta"]), float(f["beta_err"])),
           "delta_10": (float(f["delta_10"]), float(f["delta_10_err"])),
           "u_wall": (0.5 * (float(f["u_wall_lower"]) + float(f["u_wall_upper"])),
                      float(f["u_wall_err"])),
           "u_inf": (float(f["u_inf"]), float(f["u_inf_err"]))}
    for s in ("sigma_x", "sigma_y"):
        v = p[s].values[core].mean() * rho
        se = p[f"{s}_se"].values[core].mean() * rho
        out[s] = (float(v), float(se))
    mu = 0.5 * (float(p["wall_mu_lower"]) + float(p["wall_mu_upper"]))
    out["mu_wall_contacts"] = (mu, 0.5 * math.hypot(float(p["wall_mu_lower_se"]),
                                                     float(p["wall_mu_upper_se"])))
    seeds = len(str(p.attrs["seeds"]).split(","))
    # one seed's scatter (the campaign's per-seed sd): a one-seed periodic value's error
    out["seed_sd"] = {k: float(np.std(f[f"{k}_per_seed"].values, ddof=1))
                      for k in ("beta", "delta_10", "u_wall", "u_inf") if f"{k}_per_seed" in f}
    return out | {"seeds": seeds}


def lid_cost(width: float) -> dict:
    """CPU seconds per d of plate travel of the lid scene: pymunk (the campaign's windows
    files: benchmark CPU time over total travel) and LAMMPS (its preset's runs.csv)."""
    per = []
    for w in sorted((CAMPAIGN / "windows").glob(f"w{width:g}_t0_lid_free_s*.nc")):
        ds = xr.open_dataset(w, engine="netcdf4")
        a = json.loads(ds.attrs["run_attrs_json"])
        per.append(float(ds.attrs["cost_benchmark_cpu_time"]) / float(a["total_travel"]))
    out = {"pymunk_lid": float(np.mean(per)) if per else math.nan}
    if LAMMPS_LID.exists():
        import csv

        rows = [r for r in csv.DictReader(LAMMPS_LID.open())
                if r["scene"].startswith(f"w{width:g}_t0_lid_free_s")]
        v = 0.1 if width >= 40 else 0.05
        out["lammps_lid"] = (float(np.mean([float(r["stepping_s"]) / (int(r["steps"])
                                            * float(r["dt"]) * v) for r in rows]))
                             if rows else math.nan)
    return out


def z_rows(s: dict, lid: dict) -> tuple[list, float, int, float]:
    """Each quantity's periodic and reference values with z; the joint chi2, k and p."""
    rows, chi2 = [], 0.0
    for key in ("beta", "delta_10", "u_wall", "u_inf", "sigma_x", "sigma_y"):
        a, ae = s[key], s[f"{key}_se"]
        if s["seeds"] == 1:     # no scatter of its own: the lid campaign's one-seed sd
            ae = lid["seed_sd"].get(key, math.nan)
        b, be = lid[key]
        z = (a - b) / math.hypot(ae, be) if np.isfinite(ae) else math.nan
        rows.append((key, a, ae, b, be, z))
        chi2 += z * z if np.isfinite(z) else 0.0
    k = sum(np.isfinite(r[5]) for r in rows)
    return rows, chi2, k, float(stats.chi2.sf(chi2, k)) if k else math.nan


def compare_width(runs: list[xr.Dataset]) -> dict:
    s = periodic.summary(runs)
    width = float(runs[0].attrs["width"])
    lid = lid_values(width)
    rows, chi2, k, p = z_rows(s, lid)
    full = None
    if (FULL / "fits" / f"w{width:g}_t0_full_free.nc").exists():
        f_rows, f_chi2, f_k, f_p = z_rows(s, lid_values(width, FULL, "full"))
        full = {"rows": f_rows, "chi2": f_chi2, "k": f_k, "p": f_p}
    travel = [float(r["travel"].values[-1]) for r in runs]
    cost = float(np.mean([float(r.attrs["stepping_seconds"]) / t for r, t in zip(runs, travel)]))
    return {"width": width, "seeds": s["seeds"], "lid_seeds": lid["seeds"], "rows": rows,
            "chi2": chi2, "k": k, "p": p, "mu_wall": (s["mu_wall"], s["mu_wall_se"]),
            "drag": (s["drag_over_weight"], s["drag_over_weight_se"]),
            "length": float(runs[0].attrs["length"]), "grains": int(runs[0]["n_grains"]),
            "cost": cost, "full": full, **lid_cost(width)}


def markdown(results: list[dict]) -> str:
    lines = ["# The periodic column against the lid scene", "",
             ("Generated by `python studies/periodic/compare.py` from `studies/periodic/runs/` "
             "and the widths campaign (`studies/margins/`). Periodic: LAMMPS, mean ± "
             "standard error over its seeds (4 windows of 10 d each); lid: the campaign's "
             "reported values. Stresses in ρ_s g d, the core |y| < b/2. Rule for chance: "
             f"the joint χ² of a width's z over its k quantities; p < {P_CHANCE:g} differs. "
             "A width with one periodic seed takes the lid campaign's one-seed standard "
             "deviation as that seed's error (stresses: none, so no z)."), ""]
    for r in results:
        lines += [(f"## 2b = {r['width']:g} (period L = {r['length']:g} d, {r['grains']} grains; "
                  f"{r['seeds']} seeds against {r['lid_seeds']})"), "",
                  "| quantity | periodic | lid scene | z |", "|---|---|---|---|"]
        for key, a, ae, b, be, z in r["rows"]:
            lines.append(f"| {key} | {a:.3f} ± {ae:.3f} | {b:.3f} ± {be:.3f} | {z:+.2f} |")
        verdict = "differs" if r["p"] < P_CHANCE else "consistent with chance"
        lines += ["", (f"Joint χ² = {r['chi2']:.2f} over {r['k']} quantities, p = {r['p']:.3f}: "
                  f"{verdict}. The walls' stress ratio |τ|/P next to them "
                  f"{r['mu_wall'][0]:.3f} ± {r['mu_wall'][1]:.3f}; during the measurement (servo "
                  f"fixed) the rods carry {r['drag'][0]:.3f} ± {r['drag'][1]:.3f} of the weight."),
                  "", (f"Cost per d of travel as the runs recorded it, on different machines and "
                  "loads (the side-by-side CPU timing is `cost.md`): periodic (LAMMPS, wall seconds "
                  f"of stepping on this 2-core AMD EPYC VM beside other runs) {r['cost']:.1f}; "
                  "lid scene, pymunk CPU-s "
                  f"{r['pymunk_lid']:.1f} (the campaign's runs, on the Xeon VM of its "
                  f"cost.md); lid scene, LAMMPS {r.get('lammps_lid', math.nan):.1f} "
                  "(`studies/lammps/preset/runs.csv`)."), ""]
        if r["full"]:
            f = r["full"]
            lines += ["Against the free-surface column (`studies/full_column/`, 2 seeds):", "",
                      "| quantity | periodic | free-surface column | z |", "|---|---|---|---|"]
            for key, a, ae, b, be, z in f["rows"]:
                lines.append(f"| {key} | {a:.3f} ± {ae:.3f} | {b:.3f} ± {be:.3f} | {z:+.2f} |")
            lines += ["", f"Joint χ² = {f['chi2']:.2f} over {f['k']} quantities, p = "
                      f"{f['p']:.3f}: " + ("differs" if f["p"] < P_CHANCE
                                           else "consistent with chance") + ".", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", default=HERE / "runs", type=Path)
    a = ap.parse_args(argv)
    by_width = {}
    for f in sorted(a.runs.glob("w*.nc")):
        ds = xr.open_dataset(f, engine="netcdf4")
        by_width.setdefault(float(ds.attrs["width"]), []).append(ds)
    results = [compare_width(v) for _, v in sorted(by_width.items())]
    (HERE / "compare.md").write_text(markdown(results))
    print((HERE / "compare.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
