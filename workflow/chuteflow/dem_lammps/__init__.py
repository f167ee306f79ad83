"""The LAMMPS engine (GRANULAR package, soft contacts) behind the pymunk Chute's interface.

Same units as `chuteflow.dem` (lengths in d, time in sqrt(d/g), 2D grain density 1, g = 1),
same partner codes (WALL / PLATE / LID), same state and contact dicts, so that the driver
and every later stage cannot tell which engine made a run.  The packings stay pymunk's
(`chuteflow.pack`): a LAMMPS run starts from the same settled packing.

One idea a module: `library` (loading the PyPI wheel), `params` (stiffness, damping and
time step), `script` (the LAMMPS commands of a chute, pure functions), `export` (grain
states and contact records from LAMMPS arrays), `chute` (LammpsChute), `parallel` (one
instance over several MPI ranks: the communicator, whole arrays from the ranks' rows),
`mpirun` (a scene's run on several ranks: `mpiexec -n N python -m chuteflow.dem_lammps run`).
"""
from __future__ import annotations

from . import mpirun  # noqa: F401 - a run on several ranks executes it (its code version)
from .chute import LammpsChute
from .library import LammpsUnavailable, load
from .params import LammpsNumerics

__all__ = ["LammpsChute", "LammpsNumerics", "LammpsUnavailable", "load"]
