"""The DEM engines behind one interface.

Every engine is a subpackage offering `Chute` (a class with the interface of
`contract.Chute`, built as `Chute(half_width, radius, x, y, gravity, physics, numerics,
**placement)`) and `numerics(simulate)` (its numerics from the config's `simulate`
section).  `get(name)` loads one by its `simulate.engine` name; an engine is imported only
when a run asks for it (LAMMPS needs its wheel).  The pieces every engine shares (the
contact physics, the partner codes, DEMError, the guards) sit beside them here.
"""
from __future__ import annotations


def _pymunk():
    from . import pymunk

    return pymunk


def _lammps():
    from . import lammps

    return lammps


_LOADERS = {"pymunk": _pymunk, "lammps": _lammps}
ENGINES = tuple(_LOADERS)


def get(name: str):
    """The engine module of `simulate.engine` = `name`."""
    if name not in _LOADERS:
        raise ValueError(f"simulate.engine must be one of {', '.join(ENGINES)}, got {name!r}")
    return _LOADERS[name]()
