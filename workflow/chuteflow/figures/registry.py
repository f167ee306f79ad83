"""The one list of the figures: each figure's name, its drawing function and its inputs.

Read by the Snakefile (workflow/rules/common.smk: the `figure` rule's inputs and `rule all`),
by chuteflow.figures.stage (which function draws a name) and by the studies' reanalysis; so adding
a figure is one entry here and one drawing function.  Plain Python only: the Snakefile
imports this without matplotlib or pymunk.

An input is either a file below the results folder ("model/params.nc") or a selection
(folder, set): one file per scene group of a named set of groups (`scene_sets`), a list when
the set is a list, one path when it is a single group.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Figure:
    name: str                 # output stem: results/figures/{name}.png and .pdf
    draw: str                 # "module.function" below chuteflow.figures
    inputs: dict = field(default_factory=dict)
    in_all: bool = True       # part of `rule all` (False: the input is a separate study)


FIGURES = (
    Figure("fig05_velocity", "kinematics.fig_velocity",
           dict(profiles=("profiles", "vertical_free"), fits=("fits", "vertical_free"))),
    Figure("fig06_beta", "kinematics.fig_beta",
           dict(beta="fits/beta_vs_width.nc", blocked=("fits", "blocked"))),
    Figure("fig07_concentration", "kinematics.fig_concentration",
           dict(profiles=("profiles", "vertical_free"))),
    Figure("fig08_14_stress_theory", "stresses.fig_stress_theory",
           dict(profiles=("profiles", "stress_examples"), params="model/params.nc")),
    Figure("fig09_force_network", "stresses.fig_force_network",
           dict(run=("runs", "snapshot_run"))),
    Figure("fig10_stress_profiles", "stresses.fig_stress_profiles",
           dict(profile=("profiles", "calibration"))),
    Figure("fig11_model_widths", "theory.fig_model_widths",
           dict(predictions="model/predictions.nc")),
    Figure("fig13_model_tilts", "theory.fig_model_tilts",
           dict(predictions="model/predictions.nc")),
    Figure("fig_fluctuations", "stresses.fig_fluctuations",
           dict(profile=("profiles", "calibration"), params="model/params.nc")),
    Figure("fig_ngf_compare", "theory.fig_ngf_compare",
           dict(predictions="model/predictions.nc", ngf="model/ngf_predictions.nc")),
    Figure("fig_dtau", "theory.fig_dtau", dict(dtau="model/dtau_laws.nc")),
    Figure("fig_yield", "stresses.fig_yield", dict(profiles=("profiles", "vertical_free"))),
    Figure("fig_column", "stresses.fig_column",
           dict(profiles=("profiles", "vertical_free"), fits=("fits", "vertical_free"))),
    Figure("fig_tradeoff", "studies.fig_tradeoff", dict(summary="tradeoff/summary.nc"),
           in_all=False),
)
BY_NAME = {f.name: f for f in FIGURES}

# The claims table (results/summary.csv) reads every group's profile and fit.
CLAIMS_INPUTS = dict(beta="fits/beta_vs_width.nc", params="model/params.nc",
                     predictions="model/predictions.nc", profiles=("profiles", "all"),
                     fits=("fits", "all"), ngf="model/ngf_predictions.nc")


def scene_sets(groups: dict, tilt_width: float, snapshot_seed: int,
               calibration: str) -> dict:
    """The named sets of scene groups the figures select from, from the config's groups
    (group id -> its scenes, one per seed; chuteflow.core.config.groups)."""
    ids = sorted(groups)
    first = {g: sc[0] for g, sc in groups.items()}
    tilts = sorted((g for g in ids if first[g].width == tilt_width
                    and first[g].variant == "free"), key=lambda g: first[g].tilt_deg)
    # the most tilted bin beside the calibration scene (Fig. 8/14); a preset without
    # tilts shows the calibration scene alone
    tilted = max(tilts, key=lambda g: first[g].tilt_deg) if tilts else calibration
    return {
        "all": ids,
        "vertical_free": [g for g in ids if first[g].tilt_deg == 0
                          and first[g].variant == "free"],
        "tilts": tilts,
        "blocked": [g for g in ids if g.endswith("_blocked")],
        "calibration": calibration,
        "tilted_example": tilted,
        "stress_examples": sorted({calibration, tilted}),
        "snapshot_run": f"{calibration}_s{snapshot_seed}",
    }


def resolve(inputs: dict, sets: dict, root: str = "results") -> dict:
    """The paths of `inputs` (a registry entry's) below `root`."""
    out = {}
    for key, spec in inputs.items():
        if isinstance(spec, str):
            out[key] = f"{root}/{spec}"
            continue
        folder, name = spec
        chosen = sets[name]
        out[key] = (f"{root}/{folder}/{chosen}.nc" if isinstance(chosen, str)
                    else [f"{root}/{folder}/{g}.nc" for g in chosen])
    return out


def config_scene_sets(config: dict) -> dict:
    """`scene_sets` of a (checked) config."""
    from ..core.config import calibration_group, groups

    return scene_sets(groups(config), config["scenes"]["tilt_width"],
                      config["figures"]["snapshot_seed"], calibration_group(config))
