"""Re-run the stages after `fit` (model, NGF, dtau laws, claims, figures) with the current
code on an existing results folder's profiles and fits, into another folder; with
`--from-runs`, the profile and fit stages too, from the folder's DEM runs.

For a study whose DEM, profile and fit stages are bit-identical to the current code's but
whose model or figure code has changed since: no DEM rerun.  Every output records the
current commit in its provenance, like a Snakemake run's.

    python workflow/benchmarks/reanalyse.py SRC_RESULTS OUT_RESULTS [--from-runs]
        [--configfile config/config.yaml]
"""
import argparse
import shutil
import sys
from pathlib import Path

import yaml
from chuteflow import claims, figures
from chuteflow.config import calibration_group, groups
from chuteflow.stages import fit as fits
from chuteflow.stages import model, ngf, profile


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("src")
    ap.add_argument("out")
    ap.add_argument("--configfile", default="config/config.yaml")
    ap.add_argument("--from-runs", action="store_true",
                    help="coarse-grain and fit the DEM runs of SRC_RESULTS/runs again")
    a = ap.parse_args(argv)
    cfg = yaml.safe_load(Path(a.configfile).read_text())
    src, out = Path(a.src), Path(a.out)
    ids = sorted(groups(cfg))
    for sub in ("profiles", "fits"):
        (out / sub).mkdir(parents=True, exist_ok=True)
        if not a.from_runs:
            for f in (src / sub).glob("*.nc"):
                shutil.copy2(f, out / sub / f.name)
    if a.from_runs:
        for g, scenes in groups(cfg).items():
            runs = [str(src / "runs" / f"{sc.id}.nc") for sc in scenes]
            profile.run(runs, {"profile": cfg["profile"]}, str(out / "profiles" / f"{g}.nc"))
            fits.run_scene(str(out / "profiles" / f"{g}.nc"), {"fit": cfg["fit"]},
                           str(out / "fits" / f"{g}.nc"))
        vertical_free = [g for g in ids if "_t0_" in g and g.endswith("_free")]
        fits.run_beta_vs_width([str(out / "fits" / f"{g}.nc") for g in vertical_free],
                               {"fit": cfg["fit"]}, str(out / "fits" / "beta_vs_width.nc"))
    prof = [str(out / "profiles" / f"{g}.nc") for g in ids]
    fit = [str(out / "fits" / f"{g}.nc") for g in ids]
    cal = str(out / "profiles" / f"{calibration_group(cfg)}.nc")
    m = out / "model"
    m.mkdir(exist_ok=True)
    log = sys.stderr
    model.run_fit(cal, prof, {"model": cfg["model"]}, str(m / "params.nc"), log)
    model.run_predict(str(m / "params.nc"), prof, {"model": cfg["model"]},
                      str(m / "predictions.nc"), log)
    model.run_dtau_laws(prof, {"model": cfg["model"]}, str(m / "dtau_laws.nc"), log)
    ngf.run_fit(cal, {"ngf": cfg["ngf"]}, str(m / "ngf_params.nc"), log)
    ngf.run_predict(str(m / "ngf_params.nc"), str(m / "predictions.nc"), prof,
                    {"ngf": cfg["ngf"]}, str(m / "ngf_predictions.nc"), log)
    inputs = dict(beta=str(out / "fits" / "beta_vs_width.nc"), params=str(m / "params.nc"),
                  predictions=str(m / "predictions.nc"), profiles=prof, fits=fit,
                  ngf=str(m / "ngf_predictions.nc"), dtau=str(m / "dtau_laws.nc"))
    claims.make(inputs, [str(out / "summary.csv")], cfg["figures"])
    vertical = [g for g in ids if "_t0_" in g and g.endswith("_free")]
    tilted = max((g for g in ids if "_t0_" not in g), default=calibration_group(cfg),
                 key=lambda g: float(g.split("_t")[1].split("_")[0]))
    per_fig = {
        "fig05_velocity": dict(profiles=[str(out / "profiles" / f"{g}.nc") for g in vertical],
                               fits=[str(out / "fits" / f"{g}.nc") for g in vertical]),
        "fig06_beta": dict(beta=inputs["beta"]),
        "fig07_concentration": dict(profiles=[str(out / "profiles" / f"{g}.nc")
                                              for g in vertical]),
        "fig08_14_stress_theory": dict(profiles=sorted({cal, str(out / "profiles" /
                                                              f"{tilted}.nc")}),
                                       params=inputs["params"]),
        "fig10_stress_profiles": dict(profile=cal),
        "fig11_model_widths": dict(predictions=inputs["predictions"]),
        "fig13_model_tilts": dict(predictions=inputs["predictions"]),
        "fig_fluctuations": dict(profile=cal, params=inputs["params"]),
        "fig_ngf_compare": dict(predictions=inputs["predictions"], ngf=inputs["ngf"]),
        "fig_dtau": dict(dtau=inputs["dtau"]),
        "fig_yield": dict(profiles=[str(out / "profiles" / f"{g}.nc") for g in vertical]),
    }
    (out / "figures").mkdir(exist_ok=True)
    for name, inp in per_fig.items():
        figures.make(name, inp, [str(out / "figures" / f"{name}.png")], cfg)
    return 0


if __name__ == "__main__":
    sys.exit(main())
