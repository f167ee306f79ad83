"""The LAMMPS preset (`config/lammps.yaml`) over the four vertical bins, from its runs as they land.

    python studies/lammps/preset.py RESULTS [--machine "..."]

RESULTS is the preset's results folder (`results/lammps/` of `snakemake --cores 2 --configfile
config/lammps.yaml`).  Into studies/lammps/preset/:
1. collect.py's per-window files, group profiles and fits (studies/widths/collect.py; the fit
   errors from the margins campaign's seed-level variance, as the preset's own fit stage has
   them through config/config.yaml's fit.seed_variance);
2. runs.csv: per finished run its steps, stepping time and rate (the run file's own record,
   summed over resumes), the simulate benchmark's CPU time (a resumed run's covers only its
   last segment: `resumed` says so) and its overlaps;
3. equivalence.md and figures/u_lammps_pymunk.png against the margins campaign, whose seeds
   1-2 ran on these very packings at these margins (studies/lammps/equivalence.py).
Raw runs are never copied.

    python studies/lammps/preset.py --stiffer KN_RESULTS

The rigid-limit check at 2b = 16 (studies/lammps/kn/w16_kn2e4.yaml: the same seeds at twice the
stiffness): its windows, profile and fit into studies/lammps/kn/w16_kn2e4/ and its runs.csv,
then kn/w16.md, the two stiffnesses side by side with z.
"""
from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
from chuteflow.lab import campaign, open_dataset

HERE = Path(__file__).resolve().parent
OUT = Path("studies/lammps/preset")   # relative: the commands it records are a user's
STUDIES = HERE.parent
sys.path.insert(0, str(HERE))

import equivalence  # noqa: E402  (studies/lammps/equivalence.py)

FIELDS = ("scene", "n_grains", "kn", "dt", "steps", "stepping_s", "steps_per_s",
          "grain_steps_per_s", "cpu_s_benchmark", "resumed", "steady_from", "overlap_mean",
          "overlap_max_p50", "overlap_max_p99", "overlap_max")


def run_row(run_path: Path, results: Path) -> dict:
    """One finished run's cost and overlaps (fractions of d), from its file, benchmark and log."""
    ds = open_dataset(run_path, stage="simulate")
    scene = run_path.stem
    bench = results / "benchmarks" / "simulate" / f"{scene}.tsv"
    cpu = (float(list(csv.DictReader(bench.open(), delimiter="\t"))[-1]["cpu_time"])
           if bench.exists() else np.nan)
    log = results / "logs" / "simulate" / f"{scene}.log"
    resumed = log.exists() and "resuming from its checkpoint" in log.read_text()
    kn = json.loads(ds.attrs.get("params_json", "{}")).get("simulate", {}).get("lammps", {}).get("kn", "")
    omax = ds["overlap_max"].values
    return {"scene": scene, "n_grains": int(ds.attrs["n_grains"]), "kn": kn,
            "dt": float(ds.attrs["dt"]), "steps": int(ds.attrs["steps"]),
            "stepping_s": f"{float(ds.attrs['stepping_seconds']):.0f}",
            "steps_per_s": f"{float(ds.attrs['steps_per_second']):.0f}",
            "grain_steps_per_s": f"{float(ds.attrs['grain_steps_per_second']):.4g}",
            "cpu_s_benchmark": f"{cpu:.0f}", "resumed": int(resumed),
            "steady_from": f"{float(ds.attrs['steady_travel']):.1f}",
            "overlap_mean": f"{float(np.mean(ds['overlap_mean'].values)):.5f}",
            "overlap_max_p50": f"{float(np.median(omax)):.5f}",
            "overlap_max_p99": f"{float(np.percentile(omax, 99)):.5f}",
            "overlap_max": f"{float(omax.max()):.5f}"}


def write_runs(results: Path, out: Path) -> list[dict]:
    """runs.csv: the rows already there, plus every finished run not yet in it."""
    path = out / "runs.csv"
    rows = {r["scene"]: r for r in csv.DictReader(path.open())} if path.exists() else {}
    for run in sorted((results / "runs").glob("w*_t0_lid_free_s*.nc")):
        if run.stem not in rows:
            rows[run.stem] = run_row(run, results)
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        w.writerows(rows[k] for k in sorted(rows))
    return list(rows.values())


def stiffer(results: Path, group: str = "w16_t0_lid_free") -> str:
    """The preset's `group` at its stiffness against the same seeds at a stiffer one."""
    out = HERE / "kn" / "w16_kn2e4"
    cfg = campaign.load_config(Path("config/config.yaml"), Path("config/lammps.yaml"),
                              HERE / "kn" / "w16_kn2e4.yaml")
    campaign.collect_runs(results, cfg, out, f"{group}_s*.nc")
    files = sorted((out / "windows").glob(f"{group}_s*.nc"))
    p_fit = {**cfg["fit"], "seed_variance": None}
    campaign.assemble_group(cfg, out, group, files, p_fit)
    runs = write_runs(results, out)
    var_ds = open_dataset(STUDIES / "margins" / "seed_variance.nc")
    (soft, _), (hard, _) = (equivalence._lammps(OUT, group, var_ds, p_fit),
                            equivalence._lammps(out, group, var_ds, p_fit))
    rows_soft = [r for r in csv.DictReader((OUT / "runs.csv").open()) if r["scene"].startswith(group)]
    ov = lambda rows, k: "/".join(f"{100 * float(r[k]):.2f}" for r in rows)  # noqa: E731
    lines = ["| quantity | kn 1e4 (the preset) | kn 2e4 | z |", "|---|---|---|---|"]
    for q in equivalence.QUANTITIES:
        lines.append(f"| {equivalence.label(q)} | {equivalence.cell(q, soft[q])} | "
                     f"{equivalence.cell(q, hard[q])} | {equivalence.z(hard[q], soft[q]):+.2f} |")
    lines.append(f"| median per-sample largest overlap, seed by seed (% of d) | "
                 f"{ov(rows_soft, 'overlap_max_p50')} | {ov(runs, 'overlap_max_p50')} | |")
    lines.append(f"| largest overlap (% of d) | {ov(rows_soft, 'overlap_max')} | "
                 f"{ov(runs, 'overlap_max')} | |")
    text = ("LAMMPS at 2b = 16, lid scene, margins 2 × 2b, the same packings and seeds (1, 2) at the "
            "preset's kn = 10⁴ and at 2·10⁴ (`python studies/lammps/preset.py --stiffer "
            "results/lammps_w16_kn2e4`). Errors: the reported ones (the larger of bootstrap and "
            "the margins campaign's seed-level variance model); z = (2·10⁴ − 10⁴) / combined "
            "error (the same packings may correlate the two; if so this z understates a difference).\n\n" + "\n".join(lines) + "\n")
    (HERE / "kn" / "w16.md").write_text(text)
    return text


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", type=Path, nargs="?")
    ap.add_argument("--machine", default=None, help="what the runs ran on, for cost.md")
    ap.add_argument("--stiffer", type=Path, default=None,
                    help="results of studies/lammps/kn/w16_kn2e4.yaml: the 2b = 16 check")
    a = ap.parse_args(argv)
    if a.stiffer:
        print(stiffer(a.stiffer))
        return 0
    if a.results is None:
        ap.error("RESULTS (the preset's results folder) or --stiffer KN_RESULTS is needed")
    machine = ["--machine", a.machine] if a.machine else []
    subprocess.run([sys.executable, str(STUDIES / "widths" / "collect.py"), str(a.results),
                    "--config", "config/config.yaml", "--overlay", "config/lammps.yaml",
                    "--out", str(OUT), "--seed-variance", "studies/margins/seed_variance.nc",
                    *machine], check=True)   # the campaigns' collector, as a command
    rows = write_runs(a.results, OUT)
    print(f"runs.csv: {len(rows)} runs")
    resumed = [r["scene"] for r in rows if int(r["resumed"])]
    if resumed:   # a benchmark times the rule's last job only
        with open(OUT / "cost.md", "a") as fh:
            fh.write(f"\nResumed from a checkpoint: {', '.join(sorted(resumed))}; a resumed run's "
                     "benchmark covers its last segment only. The whole run's stepping time "
                     "(one rank: ≈ its CPU time) is `stepping_s` in runs.csv.\n")
    if any((OUT / "fits").glob("w*_t0_lid_free.nc")):
        equivalence.main(["--lammps", str(OUT), "--pymunk", "studies/margins",
                          "--margins", "2 × 2b"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
