"""Reanalysis: the stages after `fit` (eq. 4 model, NGF, the dtau laws, claims, figures)
with the current code on an existing folder's profiles and fits, into another folder; with
`from_runs`, the profile and fit stages too, from the folder's DEM runs.

For a study whose DEM, profile and fit stages are bit-identical to the current code's but
whose model or figure code has changed since: no DEM rerun.  Every output records the
current commit in its provenance, like a Snakemake run's.  The claims and figures read the
same inputs as in the pipeline (chuteflow.figures.registry); a figure whose inputs the folder
lacks (Fig. 9 without the DEM runs) is skipped.  The workflow's target
`studies/<study>/post/summary.csv` (workflow/rules/studies.smk) runs it on a committed
study's profiles with the configs its `study.yaml` names.
"""
from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import yaml

from ..claims import stage as claims
from ..core.config import calibration_group, groups, merge
from ..figures import registry as figure_registry
from ..figures import stage as figures
from . import fit as fits
from . import model, ngf, profile

POST = ("model", "figures", "summary.csv")   # what a study's post/ folder keeps


def _figure_inputs(fig, sets, src: Path, out: Path) -> dict:
    """A figure's inputs in the reanalysed folder, the DEM runs in the source folder."""
    runs = {k: v for k, v in fig.inputs.items() if not isinstance(v, str) and v[0] == "runs"}
    return {**figure_registry.resolve(fig.inputs, sets, str(out)),
            **figure_registry.resolve(runs, sets, str(src))}


def _paths(inp: dict) -> list[str]:
    return [p for v in inp.values() for p in ([v] if isinstance(v, str) else v)]


def _config_text(path, commit: str | None) -> str:
    """A config file's text, at `commit` when given (and the file existed there)."""
    if commit:
        import subprocess

        res = subprocess.run(["git", "show", f"{commit}:{Path(path).as_posix()}"],
                             capture_output=True, text=True)
        if res.returncode == 0:
            return res.stdout
    return Path(path).read_text()


# the sections of the stages a reanalysis reruns: always today's, so that it answers "what
# does today's analysis say of these runs" whether or not git can show the runs' commit
POST_SECTIONS = ("model", "ngf", "figures")


def merged_config(configfiles, commit: str | None = None) -> dict:
    """config.yaml and overlays, merged as Snakemake merges --configfile.  With `commit`
    (the one a study's runs ran at), each file as it was then, merged over today's
    config/config.yaml, which supplies the keys added since; the post-fit stages'
    sections (POST_SECTIONS) are today's files' in every case."""
    configfiles = list(configfiles)
    if not configfiles:
        raise ValueError("reanalysis needs at least one config file (config/config.yaml)")
    now = {}
    for f in configfiles:
        now = merge(now, yaml.safe_load(Path(f).read_text()) or {})
    if not commit:
        return now
    cfg = yaml.safe_load(Path(configfiles[0]).read_text())
    for f in configfiles:
        cfg = merge(cfg, yaml.safe_load(_config_text(f, commit)) or {})
    return {**cfg, **{k: now[k] for k in POST_SECTIONS if k in now}}


def run(src, out, cfg: dict, from_runs: bool = False, log=sys.stderr) -> None:
    """Every post-fit stage on SRC's profiles and fits (or its runs), into OUT."""
    src, out = Path(src), Path(out)
    ids = sorted(groups(cfg))
    sets = figure_registry.config_scene_sets(cfg)
    for sub in ("profiles", "fits"):
        (out / sub).mkdir(parents=True, exist_ok=True)
        if not from_runs:
            for f in (src / sub).glob("*.nc"):
                shutil.copy2(f, out / sub / f.name)
    if from_runs:
        for g, scenes in groups(cfg).items():
            runs = [str(src / "runs" / f"{sc.id}.nc") for sc in scenes]
            profile.run(runs, {"profile": cfg["profile"]}, str(out / "profiles" / f"{g}.nc"))
            fits.run_scene(str(out / "profiles" / f"{g}.nc"), {"fit": cfg["fit"]},
                           str(out / "fits" / f"{g}.nc"),
                           seed_variance=cfg["fit"].get("seed_variance"))
        fits.run_beta_vs_width([str(out / "fits" / f"{g}.nc") for g in sets["vertical_free"]],
                               {"fit": cfg["fit"]}, str(out / "fits" / "beta_vs_width.nc"))
    prof = [str(out / "profiles" / f"{g}.nc") for g in ids]
    cal = str(out / "profiles" / f"{calibration_group(cfg)}.nc")
    m = out / "model"
    m.mkdir(exist_ok=True)
    model.run_fit(cal, prof, {"model": cfg["model"]}, str(m / "params.nc"), log)
    model.run_predict(str(m / "params.nc"), prof, {"model": cfg["model"]},
                      str(m / "predictions.nc"), log)
    model.run_dtau_laws(prof, {"model": cfg["model"]}, str(m / "dtau_laws.nc"), log)
    ngf.run_fit(cal, {"ngf": cfg["ngf"]}, str(m / "ngf_params.nc"), log)
    ngf.run_predict(str(m / "ngf_params.nc"), str(m / "predictions.nc"), prof,
                    {"ngf": cfg["ngf"]}, str(m / "ngf_predictions.nc"), log)
    # the claims and the figures read what the pipeline's rules give them (figure_registry)
    claims.make(figure_registry.resolve(figure_registry.CLAIMS_INPUTS, sets, str(out)),
                [str(out / "summary.csv")], cfg["figures"])
    (out / "figures").mkdir(exist_ok=True)
    for fig in figure_registry.FIGURES:
        inp = _figure_inputs(fig, sets, src, out)
        missing = [p for p in _paths(inp) if not Path(p).exists()]
        if not fig.in_all or missing:   # e.g. Fig. 9 without the DEM runs
            print(f"{fig.name}: skipped (no {', '.join(missing) or 'study input'})", file=log)
            continue
        figures.make(fig.name, inp, [str(out / "figures" / f"{fig.name}.png")], cfg)



def study_post(study_dir, staging, configfiles, log=sys.stderr, commit: str | None = None) -> None:
    """A committed study's post/ folder (model, figures, claims) from its profiles and fits,
    with the configs its runs used (at `commit`): computed in `staging` (a results folder),
    then moved into STUDY/post/."""
    study_dir, staging = Path(study_dir), Path(staging)
    for sub in ("profiles", "fits"):
        if not any((study_dir / sub).glob("*.nc")):
            raise FileNotFoundError(f"{study_dir / sub}: no profiles/fits to reanalyse "
                                    "(a study folder holds profiles/ and fits/ from collect.py)")
    if staging.exists():
        shutil.rmtree(staging)
    run(study_dir, staging, merged_config(configfiles, commit), log=log)
    post = study_dir / "post"
    post.mkdir(exist_ok=True)
    for name in POST:
        dst = post / name
        if dst.is_dir():
            shutil.rmtree(dst)
        elif dst.exists():
            dst.unlink()
        shutil.move(str(staging / name), str(dst))


def _rebased(path: str, study_dir: Path) -> str:
    """A path recorded in a study's file, as it is from the current folder: recorded paths
    are either relative to the repository root or absolute in some checkout; both are
    rebased on the part from `studies/` on (the repository's own layout)."""
    p = Path(path)
    if p.exists():
        return str(p)
    parts = p.parts
    if "studies" in parts:
        cand = Path(*parts[parts.index("studies"):])
        if cand.exists():
            return str(cand)
    raise FileNotFoundError(f"{path} (recorded in {study_dir}/fits) not found here")


def refit(study_dir, overrides: dict, log=sys.stderr) -> list[str]:
    """Refit every fit file of a committed study folder from its own profiles, with the fit
    settings the file records changed by `overrides` (e.g. {"weighting": "none"}), and
    rebuild its beta_vs_width.nc from the same fits: a fit-setting change reaches a study
    without its DEM runs, as `snakemake` reruns only the fits for a user.  Returns the paths
    written."""
    study_dir = Path(study_dir)
    fit_dir = study_dir / "fits"
    files = sorted(f for f in fit_dir.glob("*.nc") if f.name != "beta_vs_width.nc")
    if not files:
        raise FileNotFoundError(f"{fit_dir}: no fit files to refit")
    from ..core.io import open_dataset

    # check every file first, so that a bad study or key leaves no study half refitted
    jobs = []
    for fp in files:
        with open_dataset(fp) as old:
            params = json.loads(old.attrs["params_json"])["fit"]
        unknown = sorted(set(overrides) - set(params))
        if unknown:
            raise KeyError(f"fit.{unknown[0]}: not a setting of the fit section (those of "
                           f"{fp.name}: {', '.join(sorted(params))})")
        prof = study_dir / "profiles" / fp.name
        if not prof.exists():
            raise FileNotFoundError(f"{prof}: the profile of {fp} (a study folder keeps both)")
        p = {**params, **overrides}
        if p.get("seed_variance"):
            p["seed_variance"] = _rebased(p["seed_variance"], study_dir)
        jobs.append((prof, p, fp))
    written = []
    for prof, p, fp in jobs:
        fits.run_scene(str(prof), {"fit": p}, str(fp), log=log,
                       seed_variance=p.get("seed_variance"))
        written.append(str(fp))
    bvw = fit_dir / "beta_vs_width.nc"
    if bvw.exists():
        with open_dataset(bvw) as old:
            members = [fit_dir / Path(f).name for f in json.loads(old.attrs["fits_json"])]
            params = json.loads(old.attrs["params_json"])["fit"]
        fits.run_beta_vs_width([str(f) for f in members], {"fit": {**params, **overrides}},
                               str(bvw))
        written.append(str(bvw))
    return written
