"""The LAMMPS engine (GRANULAR package, soft contacts) behind the pymunk Chute's interface.

Same units as `chuteflow.engines.pymunk` (lengths in d, time in sqrt(d/g), 2D grain density 1, g = 1),
same partner codes (WALL / PLATE / LID), same state and contact dicts, so that the driver
and every later stage cannot tell which engine made a run.  The packings stay pymunk's
(`chuteflow.simulate.pack`): a LAMMPS run starts from the same settled packing.

One idea a module: `library` (loading the PyPI wheel), `params` (stiffness, damping and
time step), `script` (the LAMMPS commands of a chute, pure functions), `export` (grain
states and contact records from LAMMPS arrays), `chute` (LammpsChute), `parallel` (one
instance over several MPI ranks: the communicator, whole arrays from the ranks' rows);
`study` cells of their own (`periodic_chute`, `shear_cell`).  A scene's run on several ranks
is the driver's (chuteflow.simulate.mpirun).
"""
from __future__ import annotations

from .chute import LammpsChute
from .library import LammpsUnavailable, load
from .params import LammpsNumerics

__all__ = ["Chute", "LammpsChute", "LammpsNumerics", "LammpsUnavailable", "load", "numerics"]

Chute = LammpsChute


def numerics(simulate: dict) -> LammpsNumerics:
    """This engine's numerics from the config's `simulate` section."""
    return LammpsNumerics.from_params(simulate["lammps"])
