"""Profile stage entry: read every seed's DEM run of a scene, coarse-grain and combine
them (chuteflow.profile.coarse), write results/profiles/{group}.nc."""
from __future__ import annotations

import sys
import time

from ..profile import coarse as profile
from ._edge import clock, finish, read, say


def profile_of_runs(run_paths: list[str], p: dict, log=sys.stderr,
                    stage: str | None = "simulate"):
    """Coarse-grain every seed's run of one scene (unsteady ones excluded unless
    `allow_unsteady`) and combine them: the profile dataset (exclusions in its
    `seeds_excluded`) and the attributes of the runs it holds.  `stage=None` also takes
    the trade study's DEM runs (same layout)."""
    per_run, seeds, attrs, excluded = [], [], [], []
    for path in run_paths:
        r = read(path, stage, require=profile.RUN_VARS)
        why = profile.excluded_because(r, p)
        if why:
            say(log, "profile", f"{path}: {why}; excluded from the profile")
            excluded.append(f"seed {r.attrs['seed']}: {why}")
            continue
        t1 = time.perf_counter()
        per_run.append(profile.coarse_grain_run(r, p))
        say(log, "profile", f"{path}: {per_run[-1].sizes['window']} steady windows, "
            f"{time.perf_counter() - t1:.1f} s (DEM took {r.attrs['wall_seconds']:.1f} s)")
        seeds.append(int(r.attrs["seed"]))
        attrs.append(dict(r.attrs))
    if not per_run:
        raise profile.ProfileError(f"{run_paths}: no run of this scene reached steady state "
                                   f"({'; '.join(excluded)}); nothing to report")
    ds = profile.combine(per_run, seeds, attrs, p)
    ds.attrs["seeds_excluded"] = "; ".join(excluded) or "none"
    return ds, attrs


def run(run_paths: list[str], cfg: dict, out_path: str, log=sys.stderr) -> None:
    """The profile stage: coarse-grain every seed's run, combine, write."""
    t0 = clock()
    ds, attrs = profile_of_runs(run_paths, cfg["profile"], log)
    finish(ds, "profile", cfg, t0, out_path, runs=[str(x) for x in run_paths],
           dem_wall_seconds=float(sum(a["wall_seconds"] for a in attrs)))
