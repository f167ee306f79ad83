"""A campaign's runs into the small files a study commits: each finished run's per-window
profile (the profile stage's coarse-graining, with the run's attributes and cost), then a
group's profile and fit from those files, as the profile and fit stages make them.  Raw runs
are never committed; a stopped machine loses no finished scene.  Used by
studies/widths/collect.py and the studies that collect a campaign of their own."""
from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import yaml

from ..core.config import merge
from ..core.io import open_dataset, provenance, write_dataset
from ..core.scene import WINDOW_STRIDE
from ..fit.fits import WEIGHTINGS, fit_errors
from ..fit.seed_variance import (
    half_summary,
    model_se_for,
    realisation_check,
    select_seeds,
    window_balance,
    write_seed_variance,
)
from ..profile import coarse as profile
from ..profile.balance import seed_mean_se, seed_persistence, seed_scatter, window_terms
from ..profile.coarse import ProfileError
from ..stages import fit as fit_stage
from ..stages.fit import run_scene as fit_scene

# a campaign's tools beside its own functions: the fit stage's weightings and errors, the
# seed-level variance and the split-half check, the balance's per-seed statistics, a
# committed study's reanalysis by today's code
__all__ = [
    "WEIGHTINGS",
    "WINDOW_STRIDE",
    "ProfileError",
    "assemble_group",
    "collect_runs",
    "fit_errors",
    "fit_scene",
    "half_summary",
    "load_config",
    "merged_config",
    "model_se_for",
    "realisation_check",
    "reanalyse",
    "seed_mean_se",
    "seed_persistence",
    "seed_scatter",
    "select_seeds",
    "window_balance",
    "window_terms",
    "write_seed_variance",
]


# the reanalysis draws figures, whose modules set matplotlib's style when imported: a study
# that draws its own must not get it by importing the lab, so these import it when called
def merged_config(configfiles, commit: str | None = None) -> dict:
    """The config a committed study's runs used (chuteflow.stages.reanalyse.merged_config)."""
    from ..stages.reanalyse import merged_config as merged

    return merged(configfiles, commit)


def reanalyse(src, out, cfg: dict, from_runs: bool = False, log=sys.stderr) -> None:
    """A committed study's stages after `fit` by today's code (chuteflow.stages.reanalyse)."""
    from ..stages.reanalyse import run

    run(src, out, cfg, from_runs=from_runs, log=log)


def load_config(base: Path, *overlays: Path) -> dict:
    """A config file with its overlays merged in order, as Snakemake's --configfile."""
    cfg = yaml.safe_load(base.read_text())
    for overlay in overlays:
        cfg = merge(cfg, yaml.safe_load(overlay.read_text()) or {})
    return cfg

def collect_runs(results: Path, cfg: dict, out: Path,
                 pattern: str = "w*_t0_lid_free_s*.nc") -> list[str]:
    """Per-window profiles of the finished runs not collected yet."""
    (out / "windows").mkdir(parents=True, exist_ok=True)
    new = []
    for run_path in sorted((results / "runs").glob(pattern)):
        scene = run_path.stem
        dest = out / "windows" / f"{scene}.nc"
        if dest.exists():
            continue
        run = open_dataset(run_path, stage="simulate", require=profile.RUN_VARS)
        if not run.attrs.get("steady", 0):
            print(f"{scene}: not steady, skipped", file=sys.stderr)
            continue
        ds = profile.coarse_grain_run(run, cfg["profile"])
        bench = results / "benchmarks" / "simulate" / f"{scene}.tsv"
        cost = {}
        if bench.exists():
            row = list(csv.DictReader(bench.open(), delimiter="\t"))[-1]
            cost = {"benchmark_s": float(row["s"]), "benchmark_cpu_time": float(row["cpu_time"])}
        keep = {k: v for k, v in run.attrs.items() if not k.endswith("_json")}
        ds.attrs.update(run_attrs_json=json.dumps(keep, default=str),
                        run_scene_json=run.attrs.get("scene_json", ""),
                        run_params_json=run.attrs.get("params_json", ""),
                        run_git_commit=run.attrs.get("git_commit", ""),
                        **{f"cost_{k}": v for k, v in cost.items()})
        ds.attrs.update(provenance("profile", {"profile": cfg["profile"]}, 0.0,
                                   run=str(run_path)))
        write_dataset(ds, dest)
        new.append(scene)
        print(f"{scene}: {ds.sizes['window']} windows collected", file=sys.stderr)
    return new

def assemble_group(cfg: dict, out: Path, g: str, files: list[Path], p_fit: dict):
    """One group's profile (profile.combine of its per-window files, as the profile stage)
    and fit; returns their paths and the seeds."""
    for sub in ("profiles", "fits"):
        (out / sub).mkdir(exist_ok=True)
    # bounds are remade by write_dataset
    per = [(d := open_dataset(f)).drop_vars([v for v in d.variables
                                             if str(v).endswith("_bounds")])
           for f in files]
    attrs = [json.loads(d.attrs["run_attrs_json"]) for d in per]
    seeds = [int(a["seed"]) for a in attrs]
    ds = profile.combine(per, seeds, attrs, cfg["profile"])
    ds.attrs["seeds_excluded"] = "none"
    ds.attrs.update(provenance("profile", {"profile": cfg["profile"]}, 0.0,
                               windows=[str(f) for f in files],
                               dem_cpu_seconds=float(sum(d.attrs.get(
                                   "cost_benchmark_cpu_time", np.nan) for d in per))))
    pp = out / "profiles" / f"{g}.nc"
    write_dataset(ds, pp)
    fp = out / "fits" / f"{g}.nc"
    fit_stage.run_scene(str(pp), {"fit": p_fit}, str(fp), log=sys.stderr,
                        seed_variance=p_fit.get("seed_variance"))
    return pp, fp, seeds
