"""The figures stage: draws one figure by its name.  Which figures there are, what each reads
and which function draws it: chuteflow.figures.registry; the drawing functions:
chuteflow.figures.  The claims table is a stage of its own (chuteflow.claims.stage, the `claims`
rule), so a change to a claim reruns no figure."""
from __future__ import annotations

from . import kinematics, stresses, studies, theory
from .registry import BY_NAME

# the modules the registry's `draw` names point into (imported here so that the stage's
# code version covers them)
_PLOTS = {m.__name__.rsplit(".", 1)[-1]: m for m in (kinematics, stresses, studies, theory)}


def drawing(name: str):
    """The function that draws figure `name` (inputs, outputs, figures config)."""
    module, function = BY_NAME[name].draw.split(".")
    return getattr(_PLOTS[module], function)


def make(name, inputs, outputs, cfg):
    drawing(name)(inputs, outputs, cfg.get("figures", cfg))
