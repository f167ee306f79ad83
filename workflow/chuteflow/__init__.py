"""chuteflow: DEM reproduction of Pouliquen & Gutfraind, Phys. Rev. E 53, 552 (1996).

Subpackages follow the pipeline, each importing only those below it: core, engines,
simulate, profile, fit, theory, claims, figures, and on top stages, pipeline, lab and
tradeoff (docs/reference.md "Code map").
"""
__version__ = "0.5.0"
