"""Tradeoff study, step 1: pack and simulate one seed of a study point, timed.

Kept apart from the analysis (chuteflow.tradeoff.analysis) so that a change to how points are
analysed never reruns their DEM: the run rule's code version hashes this module and the
DEM stages only.  Points whose DEM settings are equal share a run (`run_source`).
"""
from __future__ import annotations

import copy
import sys
import time

import xarray as xr

from .. import simulate
from ..core.io import provenance, write_dataset
from ..core.scene import Scene
from ..engines import pymunk as dem
from ..simulate import pack
from .points import DEM_SECTIONS, apply_overrides, point_named, point_seeds, split_run_id


def point_scene(point: dict, seed: int) -> Scene:
    return Scene(point["width"], point.get("tilt_deg", 0.0), seed, "free",
                 point.get("column", "lid"))


def dem_config(point: dict, cfg: dict) -> dict:
    """physics/pack/simulate for this point: the scene's production numerics (wide bins
    take `simulate.wide_numerics`), then the point's overrides on top."""
    base = {k: copy.deepcopy(cfg[k]) for k in DEM_SECTIONS}
    base["simulate"] = simulate.scene_params(base["simulate"], float(point["width"]),
                                             n_seeds=len(point_seeds(point)),
                                             column=point.get("column", "lid"))
    return apply_overrides(base, point.get("overrides", {}), DEM_SECTIONS)


def run_dem(point: dict, seed: int, cfg: dict, log=sys.stderr,
            checkpoint: simulate.Checkpoint | None = None) -> xr.Dataset:
    """Pack and simulate one seed of a point; a guard's stop becomes a failed record.
    With a checkpoint, a killed run resumes (the packing is made again: deterministic)."""
    c = dem_config(point, cfg)
    sc = point_scene(point, seed)
    t0 = time.perf_counter()
    try:
        pk = pack.make_packing(sc, c["pack"], c["physics"], log)
        t1 = time.perf_counter()
        run = simulate.run_scene(sc, pk, c["physics"], c["simulate"], log, checkpoint)
        run.attrs.update(failed=0, failure="", dem_seconds=time.perf_counter() - t1,
                         pack_seconds=t1 - t0)
    except dem.DEMError as exc:
        message = f"{type(exc).__name__}: {exc}"
        print(f"[tradeoff {point['name']} seed {seed}] failed: {message}", file=log, flush=True)
        run = xr.Dataset(attrs={"failed": 1, "failure": message, "seed": seed,
                                "dem_seconds": time.perf_counter() - t0,
                                "title": f"failed tradeoff run {point['name']} seed {seed}"})
    run.attrs.update(point=point["name"], width=sc.width, tilt_deg=sc.tilt_deg)
    return run


# --- I/O edge -------------------------------------------------------------------
def run_dem_io(run_id: str, cfg: dict, out_path: str, log=sys.stderr):
    t0 = time.perf_counter()
    name, seed = split_run_id(run_id)
    point = point_named(cfg["tradeoff"]["points"], name)
    ckpt = simulate.Checkpoint.for_output(out_path, run_id, point, dem_config(point, cfg))
    ds = run_dem(point, seed, cfg, log, ckpt)
    ds.attrs.update(provenance("tradeoff", cfg, time.perf_counter() - t0, point=point))
    write_dataset(ds, out_path)
    ckpt.remove()
