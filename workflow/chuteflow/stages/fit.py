"""Fit stage entries: a scene's shear-zone fit from its profile (results/fits/{group}.nc)
and beta against the bin width from the scenes' fits (chuteflow.fit.fits)."""
from __future__ import annotations

import sys

from ..fit import fits, reported
from ._edge import clock, finish, read, say


def run_scene(profile_path: str, cfg: dict, out_path: str, log=None,
              seed_variance: str | None = None) -> None:
    """The fit of one scene: plug-plus-parabola, bootstrap errors, the error model (with the
    seed-level variance file `seed_variance`, the rule's input that fit.seed_variance names,
    if any)."""
    log = log or sys.stderr
    t0 = clock()
    p = cfg["fit"]
    prof = read(profile_path, "profile", require=("u_window", "seed"))
    res = fits.fit_profile(prof, p)
    say(log, "fit", f"{profile_path}: beta = {res['beta']:.2f} d "
        f"[{res['beta_lo']:.2f}, {res['beta_hi']:.2f}], U_inf = {res['u_inf']:.3f}, "
        f"wall u = {res['u_wall_lower']:.3f}/{res['u_wall_upper']:.3f}"
        f"{' (layers merged)' if res['merged'] else ''}")
    var_ds = read(seed_variance, None, require=("width",)) if seed_variance else None
    ds = reported.fit_dataset(prof, res, p, var_ds, group=str(profile_path))
    if not int(ds["profile_steady"]):
        say(log, "fit", f"WARNING {profile_path} is flagged unsteady (flux "
            f"{float(prof['flux']):.3f}); the fit is recorded but flagged")
    finish(ds, "fit", cfg, t0, out_path, profile=str(profile_path))


def run_beta_vs_width(fit_paths: list[str], cfg: dict, out_path: str) -> None:
    """beta (and the shape-free widths, errors, checks) against the bin width 2b."""
    t0 = clock()
    ds = fits.beta_vs_width([read(f, "fit", require=("beta",)) for f in fit_paths])
    finish(ds, "fit", cfg, t0, out_path, fits=[str(f) for f in fit_paths])
