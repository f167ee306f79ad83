"""Model stage entries: calibrate eq. 4 (results/model/params.nc), predict every scene
(predictions.nc) and test the dtau laws (dtau_laws.nc), from chuteflow.theory.model."""
from __future__ import annotations

import sys
from pathlib import Path

from ..fit.adapters import usable
from ..theory import model
from ._edge import clock, finish, read, say

PROFILE_FIELDS = ("u", "u_se")


def run_fit(calibration_path, profile_paths, cfg, out_path, log=None):
    """alpha, dtau fitted at the calibration scene (or to every usable scene)."""
    log = log or sys.stderr
    t0 = clock()
    p = cfg["model"]
    cal = read(calibration_path, "profile", require=PROFILE_FIELDS)
    model.check_calibration(cal, str(calibration_path))
    sources = ([read(f, "profile", require=PROFILE_FIELDS) for f in profile_paths]
               if p["global_fit"] else [cal])
    ds = model.parameters_dataset(cal, sources, p, calibration=str(calibration_path))
    v = {k: float(ds[k]) for k in ("alpha", "alpha_se", "dtau", "dtau_se", "phi_deg",
                                   "chi2_per_dof", "validity_limit_deg")}
    say(log, "model", f"alpha = {v['alpha']:.3f} +- {v['alpha_se']:.3f}, dtau = "
        f"{v['dtau']:.3f} +- {v['dtau_se']:.3f} (phi = {v['phi_deg']:g} deg, chi2/dof = "
        f"{v['chi2_per_dof']:.2f}); u < 0 at the lower wall from "
        f"{v['validity_limit_deg']:.1f} deg")
    finish(ds, "model", cfg, t0, out_path)


def run_predict(params_path, profile_paths, cfg, out_path, log=None):
    """Every scene predicted with the calibrated parameters; errors per scene."""
    log = log or sys.stderr
    t0 = clock()
    par = read(params_path, "model", require=("alpha", "dtau", "phi_deg"))
    a, dtau, phi = float(par["alpha"]), float(par["dtau"]), float(par["phi_deg"])
    profs = [read(f, "profile", require=("u", "tau", "sigma_y")) for f in profile_paths]
    res = [model.predict_scene(d, a, dtau, phi, log) for d in profs]
    labels = [str(Path(f).stem) for f in profile_paths]
    for name, r in zip(labels, res):
        say(log, "model", f"{name}: rms error closed form {r['rms']:.3f} (paper's parameters "
            f"{r['rms_paper']:.3f}), with measured stresses {r['rms_measured']:.3f}"
            f"{'  (beyond validity limit: u<0 at lower wall)' if r['beyond'] else ''}")
    finish(model.predictions_dataset(profs, labels, res, a, dtau, phi), "model", cfg, t0,
           out_path)


def run_dtau_laws(profile_paths, cfg, out_path, log=None):
    """dtau per scene and the two global laws (results/model/dtau_laws.nc)."""
    log = log or sys.stderr
    t0 = clock()
    pairs = [(Path(f).stem, read(f, "profile", require=(*PROFILE_FIELDS, "sigma_y")))
             for f in profile_paths]
    pairs = [(n, d) for n, d in pairs if usable(d)]
    names, profs = [n for n, _ in pairs], [d for _, d in pairs]
    ds = model.dtau_laws_dataset(names, profs, cfg["model"])
    for d, dt, se, sm in zip(profs, ds["dtau"].values, ds["dtau_se"].values,
                             ds["sigma_mean"].values):
        say(log, "dtau", f"{d.attrs['title']}: dtau = {dt:.3f} +- {se:.3f}, sigma_mean = "
            f"{sm:.2f}")
    say(log, "dtau", f"constant: chi2/dof {float(ds['const_chi2_per_dof']):.2f}; proportional: "
        f"{float(ds['prop_chi2_per_dof']):.2f}")
    finish(ds, "model", cfg, t0, out_path)
