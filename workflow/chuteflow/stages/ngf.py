"""NGF stage entries: fit the nonlocal granular fluidity at the calibration scene
(results/model/ngf_params.nc) and predict every scene beside the Eyring model
(ngf_predictions.nc), from chuteflow.theory.ngf."""
from __future__ import annotations

import sys

from ..theory import ngf
from ._edge import clock, finish, read, say


def run_fit(calibration_path, cfg, out_path, log=None, rheology_path=None):
    """A and mu_s: read from the material's measurement (ngf.parameters: measured, the file
    ngf.rheology) or fitted with the wall fluidity at the calibration scene."""
    log = log or sys.stderr
    t0 = clock()
    cal = read(calibration_path, "profile", require=("u", "u_se", "tau"))
    rheo = None
    if cfg["ngf"].get("parameters", "fit") == "measured":
        rheo = read(rheology_path or cfg["ngf"]["rheology"], "rheology",
                    require=("mu_s", "mu_s_se", "A", "A_se", "mu_s_at_bound", "A_at_bound"))
    ds = ngf.parameters_dataset(cal, cfg["ngf"], calibration=str(calibration_path),
                                rheology=rheo)
    v = {k: float(ds[k]) for k in ("A", "mu_s", "mu_max", "c", "chi2_per_dof")}
    say(log, "ngf", f"A = {v['A']:.3f}, mu_s = {v['mu_s']:.4f} ({ds.attrs['source']}; mu at "
        f"the calibration wall {v['mu_max']:.4f}), c = {v['c']:.3f}, "
        f"chi2/dof = {v['chi2_per_dof']:.2f}")
    finish(ds, "ngf", cfg, t0, out_path)


def run_predict(params_path, eyring_path, profile_paths, cfg, out_path, log=None):
    """NGF predictions of every scene, rms errors beside the Eyring model's."""
    log = log or sys.stderr
    t0 = clock()
    par = read(params_path, "ngf", require=("A", "mu_s", "c"))
    eyr = read(eyring_path, "model", require=("rms_error", "u_model"))
    profs = [read(f, "profile") for f in profile_paths]
    labels = [str(f).rsplit("/", 1)[-1][:-3] for f in profile_paths]  # the scene group
    ds = ngf.predictions_dataset(par, eyr, profs, labels, cfg["ngf"])
    for i, name in enumerate(labels):
        say(log, "ngf", f"{name}: rms error NGF {float(ds['rms_error_ngf'][i]):.3f} vs Eyring "
            f"{float(ds['rms_error_eyring'][i]):.3f}; beta NGF "
            f"{float(ds['beta_ngf'][i]):.2f} vs DEM {float(ds['beta_dem'][i]):.2f} d")
    finish(ds, "ngf", cfg, t0, out_path)
