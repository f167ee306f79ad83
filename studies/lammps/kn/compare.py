"""The stiffness series: LAMMPS at 2b = 10 (lid scene, 2 seeds x 4 windows, the same pymunk
packings) at kn = 3e3, 1e4 (the production value), 3e4 and 1e5 (dt shrinking as kn^-1/2), and
pymunk's rigid contacts beside them.  Is the soft engine at the rigid limit?

    python studies/lammps/kn/compare.py collect KN=RESULTS_ROOT [...]   # small files into kn<KN>/
    python studies/lammps/kn/compare.py                                  # kn.md, figures/u_kn.png

Each KN's runs: `snakemake results/lammps_kn<KN>/fits/w10_t0_lid_free.nc --cores 1
--configfile config/lammps.yaml studies/lammps/kn/kn<KN>.yaml` (kn 1e4: config/lammps.yaml
with studies/widths/overlay.yaml, results/lammps/).  `collect` copies the group profile, fit and simulate benchmarks
and writes runs.csv (per run: overlaps, steps, CPU time) from the run files.
"""
from __future__ import annotations

import csv
import math
import shutil
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
import yaml
from chuteflow import lab
from chuteflow.lab import open_dataset, u_side_by_side

HERE = Path(__file__).resolve().parent
LAMMPS, WIDTHS = HERE.parent, HERE.parents[1] / "widths"
GROUP = "w10_t0_lid_free"
QUANTITIES = ("beta", "delta_10", "u_wall", "u_inf", "momentum_balance")
# today's fit settings (config/config.yaml); errors from the seed-variance model here
P_FIT = {**yaml.safe_load((HERE.parents[2] / "config/config.yaml").read_text())["fit"],
         "seed_variance": None}


def collect(kn: str, root: Path) -> None:
    dst = HERE / f"kn{kn}"
    for sub in ("profiles", "fits"):
        (dst / sub).mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / sub / f"{GROUP}.nc", dst / sub / f"{GROUP}.nc")
    (dst / "benchmarks").mkdir(exist_ok=True)
    rows = []
    for run in sorted((root / "runs").glob(f"{GROUP}_s*.nc")):
        seed = run.stem.rsplit("_s", 1)[1]
        bench = root / "benchmarks" / "simulate" / f"{run.stem}.tsv"
        shutil.copy2(bench, dst / "benchmarks" / bench.name)
        cpu = float(list(csv.DictReader(bench.open(), delimiter="\t"))[-1]["cpu_time"])
        ds = open_dataset(run, stage="simulate")
        omax = ds["overlap_max"].values
        rows.append({"seed": seed, "kn": kn, "dt": ds.attrs["dt"], "steps": ds.attrs["steps"],
                     "overlap_mean": f"{float(np.mean(ds['overlap_mean'].values)):.5f}",
                     "overlap_max": f"{float(omax.max()):.5f}",
                     "overlap_max_p50": f"{float(np.median(omax)):.5f}",
                     "steady_from": ds.attrs["steady_travel"],
                     "cpu_seconds": f"{cpu:.1f}"})
    with open(dst / "runs.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"kn {kn}: {len(rows)} runs from {root} -> {dst}")


def _values(folder: Path, var_ds) -> dict:
    return lab.reported_values(open_dataset(folder / "profiles" / f"{GROUP}.nc"), P_FIT, var_ds,
                                QUANTITIES)


def _runs(folder: Path) -> list[dict]:
    with open(folder / "runs.csv") as fh:
        return list(csv.DictReader(fh))


def _pm(v: dict, q: str, scale: float = 1.0) -> str:
    return f"{scale * v[q][0]:.3f} ± {scale * v[q][1]:.3f}"


def report() -> int:
    var_ds = open_dataset(WIDTHS / "seed_variance.nc")
    kns = sorted((p.name[2:] for p in HERE.glob("kn*") if p.is_dir()), key=float)
    ref = _values(WIDTHS, None)      # pymunk, 8 seeds, its own between-seed errors
    lines = [("| kn (m g/d) | dt | β (d) | δ₁₀ (d) | wall slip (V) | U∞ (V) | balance (%) | "
              "overlap mean / median max / max (% of d) | CPU min a run | β z vs pymunk |"),
             "|---|---|---|---|---|---|---|---|---|---|"]
    for kn in kns:
        v, runs = _values(HERE / f"kn{kn}", var_ds), _runs(HERE / f"kn{kn}")
        ov = [100 * np.mean([float(r[k]) for r in runs]) if k != "overlap_max" else
              100 * max(float(r[k]) for r in runs) for k in ("overlap_mean", "overlap_max_p50",
                                                               "overlap_max")]
        dt = float(runs[0]["dt"])
        z = (v["beta"][0] - ref["beta"][0]) / math.hypot(v["beta"][1], ref["beta"][1])
        lines.append(f"| {float(kn):.0e} | {dt:.1e} | {_pm(v, 'beta')} | {_pm(v, 'delta_10')} | "
                     f"{_pm(v, 'u_wall')} | {_pm(v, 'u_inf')} | {_pm(v, 'momentum_balance', 100)} | "
                     f"{ov[0]:.2f} / {ov[1]:.2f} / {ov[2]:.2f} | "
                     f"{np.mean([float(r['cpu_seconds']) for r in runs]) / 60:.1f} | {z:+.2f} |")
    r = ref
    lines.append(f"| pymunk (rigid), 8 seeds | 0.02 | {r['beta'][0]:.3f} ± {r['beta'][1]:.3f} | "
                 f"{r['delta_10'][0]:.3f} ± {r['delta_10'][1]:.3f} | {r['u_wall'][0]:.3f} ± "
                 f"{r['u_wall'][1]:.3f} | {r['u_inf'][0]:.3f} ± {r['u_inf'][1]:.3f} | "
                 f"{100 * r['momentum_balance'][0]:.3f} ± {100 * r['momentum_balance'][1]:.3f} | "
                 f"— | 0.3 | |")
    u_side_by_side([GROUP], [(HERE / f"kn{k}", f"LAMMPS kn {float(k):.0e}", "-") for k in kns]
                   + [(WIDTHS, "pymunk (rigid), 8 seeds", "k--")],
                   HERE / "figures" / "u_kn.png",
                   "u(y) at 2b = 10 against the contact stiffness; bands ±2 s.e.")
    text = ("# The stiffness series (LAMMPS, 2b = 10, 2 seeds × 4 windows)\n\n"
            "Made by `python studies/lammps/kn/compare.py` from the files `collect` copied into "
            "`kn*/`. Errors: the larger of the bootstrap's and the widths campaign's "
            "seed-level variance model (2 seeds cannot estimate their own scatter); pymunk: "
            "its 8 seeds' own. z = (LAMMPS − pymunk) / combined error.\n\n" + "\n".join(lines) + "\n")
    (HERE / "kn.md").write_text(text)
    print(text)
    return 0


def main(argv) -> int:
    if argv and argv[0] == "collect":
        for arg in argv[1:]:
            kn, root = arg.split("=", 1)
            collect(kn, Path(root))
        return 0
    return report()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
