"""What a preset (a config overlay: draft, default, paper) costs and achieves, from real
reproductions: `python -m chuteflow presets-table draft=results_draft default=results`.

Reads only finished outputs of a results folder: the rules' benchmark files (cost), the
β(2b) fits (precision) and the 2b = 16 profile (u(y) against a reference profile). With
`--project paper=config/paper.yaml` it adds a preset that was not run, projected from the
runs of the first real one (its measured DEM cost per step, its steady onsets, the overlay's
seeds and windows). Touches no result; prints markdown.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

# The rules whose benchmark files make up a reproduction (the trade study is separate).
REPRODUCTION_RULES = ("pack", "simulate", "profile", "fit", "model", "figures")
DEM_RULES = ("pack", "simulate")
REFERENCE_WIDTH = 16.0


class PresetError(ValueError):
    """A results folder that lacks what the table needs (names the file)."""


def _benchmark(f: Path) -> dict:
    """The one record of a Snakemake benchmark file."""
    with open(f) as fh:
        return next(csv.DictReader(fh, delimiter="\t"))


def benchmark_rows(results: Path) -> list[dict]:
    """One row per job: rule, job name, wall s, CPU s, end time (the file's mtime)."""
    rows = []
    for rule in REPRODUCTION_RULES:
        for f in sorted((results / "benchmarks" / rule).rglob("*.tsv")):
            rec = _benchmark(f)
            cpu = float(rec.get("cpu_time") or "nan")
            rows.append({"rule": rule, "job": f.stem, "s": float(rec["s"]),
                         "cpu_s": cpu if math.isfinite(cpu) else float(rec["s"]),
                         "end": f.stat().st_mtime})
    if not rows:
        raise PresetError(f"{results}/benchmarks: no benchmark files of a reproduction")
    return rows


def cost(rows: list[dict]) -> dict:
    """Core-hours (CPU time, robust to other load) and the wall span of the jobs."""
    start = min(r["end"] - r["s"] for r in rows)
    end = max(r["end"] for r in rows)
    return {"core_hours": sum(r["cpu_s"] for r in rows) / 3600,
            "dem_core_hours": sum(r["cpu_s"] for r in rows if r["rule"] in DEM_RULES) / 3600,
            "wall_seconds": end - start, "jobs": len(rows)}


def precision(results: Path, reference: Path | None) -> dict:
    import xarray as xr

    bw = results / "fits" / "beta_vs_width.nc"
    if not bw.exists():
        raise PresetError(f"{bw}: missing (run the fits first)")
    with xr.open_dataset(bw) as ds:
        # the reported error (covers another realisation) where the fits have one
        err = "beta_err" if "beta_err" in ds else "beta_se"
        out = {"width": ds["width"].values.tolist(), "beta": ds["beta"].values.tolist(),
               "beta_se": ds[err].values.tolist(), "error": err}
    out["u_rms_error"] = out["u_rms_error_se"] = math.nan
    prof = results / "profiles" / f"w{REFERENCE_WIDTH:g}_t0_lid_free.nc"
    if reference is not None and prof.exists():
        with xr.open_dataset(prof) as p, xr.open_dataset(reference) as r:
            u, u_ref = p["u"].values, r["u"].values
            if u.shape != u_ref.shape:
                raise PresetError(f"{prof} and {reference}: different y bins")
            out["u_rms_error"] = float(np.sqrt(np.nanmean((u - u_ref) ** 2)))
            # the part of it that is this run's own noise
            out["u_rms_error_se"] = float(np.sqrt(np.nanmean(p["u_se"].values ** 2)))
    return out


def _run_records(results: Path) -> list[dict]:
    """Per DEM run of a reproduction: scene, CPU seconds per step, its steady onset."""
    import xarray as xr

    recs = []
    for f in sorted((results / "benchmarks" / "simulate").glob("*.tsv")):
        run = results / "runs" / f"{f.stem}.nc"
        if not run.exists():
            raise PresetError(f"{run}: missing (the projection needs the runs' attributes)")
        rec = _benchmark(f)
        with xr.open_dataset(run) as ds:
            a = ds.attrs
            recs.append({"scene": f.stem.rsplit("_s", 1)[0], "cpu_per_step":
                         float(rec["cpu_time"]) / float(a["steps"]),
                         "steps_per_travel": 1.0 / (float(a["plate_speed"]) * float(a["dt"])),
                         "onset": float(a["steady_travel"]),
                         "window_travel": float(a["window_travel"])})
    return recs


def project(results: Path, seeds: int, windows: int, cores=(2, 16, 64)) -> dict:
    """A preset that was not run: each scene's runs at the measured CPU cost per step,
    travel = the measured steady onset + `windows` windows, times `seeds`; wall time on N
    cores bounded below by the longest single run (longest-first scheduling)."""
    recs = _run_records(results)
    by_scene: dict[str, list] = {}
    for r in recs:
        by_scene.setdefault(r["scene"], []).append(
            r["cpu_per_step"] * r["steps_per_travel"] * (r["onset"] + windows * r["window_travel"]))
    jobs = sorted([float(np.mean(v)) for v in by_scene.values() for _ in range(seeds)],
                  reverse=True)
    walls = {}
    for n in cores:
        load = [0.0] * n
        for j in jobs:
            load[int(np.argmin(load))] += j
        walls[n] = max(load)
    return {"dem_core_hours": sum(jobs) / 3600, "wall_seconds": walls,
            "seeds_measured": len(recs) / len(by_scene)}


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600} h {s % 3600 // 60:02d} min" if s >= 3600 else f"{s // 60} min {s % 60:02d} s"


def projected_beta_errors(p: dict, n0: float, seeds: int, windows: int,
                          seed_variance: Path | None = None) -> list[float]:
    """β's error in a preset of `seeds` x `windows`: from the seed-level variance model
    (chuteflow.fit.seed_variance) where it has the width, else the real run's error scaled as
    1/sqrt(seeds) (the seed part falls only so fast; a 2-seed error is itself uncertain)."""
    import xarray as xr

    from ..fit.seed_variance import model_se_for

    var = xr.open_dataset(seed_variance) if seed_variance else None
    out = []
    for w, s in zip(p["width"], p["beta_se"], strict=True):
        m = model_se_for(var, float(w), "beta", seeds, windows)
        out.append(m if math.isfinite(m) else s * math.sqrt(n0 / seeds))
    if var is not None:
        var.close()
    return out


def table(real: list[tuple[str, Path]], reference: Path | None,
          projected: list[tuple[str, int, int]] = (), seed_variance: Path | None = None) -> str:
    header = ("| preset | run | core-hours (DEM) | wall time, 2 cores | β ± reported error (d) "
              f"per 2b | rms u(y) error at 2b = {REFERENCE_WIDTH:g} (its own noise) |")
    lines = [header, "|---|---|---|---|---|---|"]
    first = None
    for name, res in real:
        c, p = cost(benchmark_rows(res)), precision(res, reference)
        first = first or (res, p)
        betas = ", ".join(f"{w:g}: {b:.2f} ± {s:.2f}" for w, b, s in
                          zip(p["width"], p["beta"], p["beta_se"], strict=True))
        lines.append(f"| {name} | measured, {c['jobs']} jobs | {c['core_hours']:.2f} "
                     f"({c['dem_core_hours']:.2f}) | {_hms(c['wall_seconds'])} | {betas} | "
                     f"{p['u_rms_error']:.3f} ({p['u_rms_error_se']:.3f}) |")
    for name, seeds, windows in projected:
        if first is None:
            raise PresetError("a projection needs one real reproduction to scale from")
        res, p = first
        pr = project(res, seeds, windows)
        errs = projected_beta_errors(p, pr["seeds_measured"], seeds, windows, seed_variance)
        betas = ", ".join(f"{w:g}: ≈ {s:.2f}" for w, s in zip(p["width"], errs, strict=True))
        walls = " / ".join(f"{_hms(pr['wall_seconds'][n])} on {n}" for n in (2, 16, 64))
        lines.append(f"| {name} | projected ({seeds} seeds × {windows} windows, from "
                     f"{real[0][0]}) | — "
                     f"({pr['dem_core_hours']:.1f}) | {walls} cores | error {betas} | "
                     f"— |")
    return "\n".join(lines) + "\n"


def overlay_size(overlay: Path, base: Path) -> tuple[int, int]:
    """Seeds and measured windows of a config overlay merged over the base config."""
    import yaml

    from ..core.config import merge

    if not overlay.exists():
        raise PresetError(f"{overlay}: no such config overlay")
    cfg = merge(yaml.safe_load(base.read_text()), yaml.safe_load(overlay.read_text()) or {})
    return len(cfg["scenes"]["seeds"]), int(cfg["simulate"]["measure_windows"])
