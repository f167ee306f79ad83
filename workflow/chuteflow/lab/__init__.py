"""The study API: what a script under studies/ imports from chuteflow, and nothing else.

A study reads and writes the pipeline's self-describing files, runs scenes, coarse-grains,
fits and draws as the stages do, through these names (docs/reference.md, "Study API"); the
lab's own modules hold the tools of particular kinds of study: `campaign` (a campaign's runs
into committed small files, its seed-level variance and balance), `series` (resumable series
of study cells), `periodic` and `rheology` (the periodic column and the material's cells),
`scenes` (two scenes' fits side by side), `stats` (differences over errors from few seeds),
`benchmarks` (the engines' and the driver's insides, for timing and replay studies).  A module of the pipeline can move without a study changing:
only this room follows it.
"""
from __future__ import annotations

from ..core import paper
from ..core.io import keeping_unchanged_files, open_dataset, provenance, write_dataset
from ..core.scene import Scene, scene_params
from ..engines import get as engine
from ..fit.fits import fit_profile, fit_shear_zone
from ..fit.reported import reported_values
from ..profile.coarse import combine as combine_profiles
from ..simulate import run_scene
from ..simulate.pack import make_packing
from ..stages.fit import run_beta_vs_width as beta_vs_width
from ..stages.profile import profile_of_runs
from ..theory.model import binned_profile
from ..theory.ngf import predict_scene as predict_ngf
from .campaign import load_config


# The figure modules set matplotlib's style when imported: a study that draws its own figures
# must not get it by importing the API, so these two import them when called.
def make_figure(name: str, inputs: dict, outputs: list, cfg: dict) -> None:
    """Draw the registry's figure `name` (chuteflow.figures.stage.make)."""
    from ..figures.stage import make

    make(name, inputs, outputs, cfg)


def u_side_by_side(*args, **kwargs):
    """Two studies' u(y) side by side (chuteflow.figures.studies.u_side_by_side)."""
    from ..figures.studies import u_side_by_side as draw

    return draw(*args, **kwargs)

__all__ = [
    "Scene",
    "beta_vs_width",
    "binned_profile",
    "combine_profiles",
    "engine",
    "fit_profile",
    "fit_shear_zone",
    "keeping_unchanged_files",
    "load_config",
    "make_figure",
    "make_packing",
    "open_dataset",
    "paper",
    "predict_ngf",
    "profile_of_runs",
    "provenance",
    "reported_values",
    "run_scene",
    "scene_params",
    "u_side_by_side",
    "write_dataset",
]
