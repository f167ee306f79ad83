"""chuteflow: DEM reproduction of Pouliquen & Gutfraind, Phys. Rev. E 53, 552 (1996).

Modules mirror the pipeline stages: pack, simulate (with the pymunk engine in dem),
profile, fits, model, figures; scene, io and config are shared.
"""
__version__ = "0.1.0"
