"""The figures stage: draws one figure (or the claims table) by its name.  Which figures
there are, what each reads and which function draws it: chuteflow.figure_registry; the
drawing functions: chuteflow.plots; the claims table: chuteflow.claims."""
from __future__ import annotations

from . import claims
from .figure_registry import BY_NAME
from .plots import kinematics, stresses, studies, theory

# the modules the registry's `draw` names point into (imported here so that the stage's
# code version covers them)
_PLOTS = {m.__name__.rsplit(".", 1)[-1]: m for m in (kinematics, stresses, studies, theory)}


def drawing(name: str):
    """The function that draws figure `name` (inputs, outputs, figures config)."""
    module, function = BY_NAME[name].draw.split(".")
    return getattr(_PLOTS[module], function)


def make(name, inputs, outputs, cfg):
    fig_cfg = cfg.get("figures", cfg)
    if name == "claims":
        claims.make(inputs, outputs, fig_cfg)
    else:
        drawing(name)(inputs, outputs, fig_cfg)
