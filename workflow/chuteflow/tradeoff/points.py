"""The tradeoff study's points as data: which overrides reach the DEM, which seeds a point
runs, which run a point shares.  Pure functions of the study's config, imported by the
Snakefile (so parsing the workflow imports neither pymunk nor xarray) and by
chuteflow.tradeoff.run."""
from __future__ import annotations

import copy
import json

DEM_SECTIONS = ("physics", "pack", "simulate")
SECTIONS = DEM_SECTIONS + ("profile",)


def apply_overrides(cfg: dict, overrides: dict, sections=SECTIONS) -> dict:
    """Copy of the config sections with dotted-key overrides, e.g. simulate.numerics.dt.

    Overrides of sections not in `sections` are checked and skipped (the DEM step does
    not see profile overrides)."""
    out = {k: copy.deepcopy(cfg[k]) for k in sections}
    for key, value in overrides.items():
        parts = key.split(".")
        if parts[0] not in SECTIONS:
            raise KeyError(f"tradeoff override {key!r}: first part must be one of {SECTIONS}")
        if parts[0] not in out:
            continue
        d = out[parts[0]]
        for p in parts[1:-1]:
            if not isinstance(d.get(p), dict):
                raise KeyError(f"tradeoff override {key!r}: no such key in config section")
            d = d[p]
        if parts[-1] not in d:
            raise KeyError(f"tradeoff override {key!r}: no such key in config section")
        d[parts[-1]] = value
    return out


def point_named(points: list[dict], name: str) -> dict:
    return next(p for p in points if p["name"] == name)


def dem_overrides(point: dict) -> dict:
    """The point's overrides that reach the DEM (physics/pack/simulate)."""
    return {k: v for k, v in point.get("overrides", {}).items()
            if k.split(".")[0] in DEM_SECTIONS}


def point_seeds(point: dict) -> list[int]:
    return [int(s) for s in point.get("seeds", [1])]


def _dem_signature(point: dict) -> str:
    return json.dumps([float(point["width"]), float(point.get("tilt_deg", 0.0)),
                       point.get("column", "lid"), dem_overrides(point)], sort_keys=True)


def run_source(points: list[dict], name: str, seed: int) -> str:
    """Run id '{point}_s{seed}' of the DEM run that point `name` uses for `seed`: the first
    point in the study with the same scene and DEM overrides that runs this seed."""
    sig = _dem_signature(point_named(points, name))
    for p in points:
        if _dem_signature(p) == sig and seed in point_seeds(p):
            return f"{p['name']}_s{seed}"
    raise KeyError(f"tradeoff point {name!r} does not run seed {seed}")


def split_run_id(run_id: str) -> tuple[str, int]:
    name, seed = run_id.rsplit("_s", 1)
    return name, int(seed)
