"""The engines' and the driver's insides, for the studies that time or replay them
(studies/speed/, studies/lammps/mpi_speed.py, studies/periodic/cost.py): a chute built from
a packing, the driver's scene run step by step, the periodic column's cell and recorder, the
guards, the lid's load, the MPI starter."""
from __future__ import annotations

from ..core.geometry import measurement_margin
from ..engines.contract import DEMError
from ..engines.guards import check_sustained_overlap
from ..engines.lammps.params import LammpsNumerics
from ..pipeline.resources import mpi_launcher
from ..simulate.driver import SceneRun, make_chute
from ..simulate.lid import lid_force
from ..simulate.periodic import PeriodicRecorder, column_spec

__all__ = ["DEMError", "LammpsNumerics", "PeriodicRecorder", "SceneRun", "check_sustained_overlap",
           "column_spec", "lid_force", "make_chute", "measurement_margin", "mpi_launcher",
           "periodic_column_run"]


def periodic_column_run(spec, numerics, progress=None):
    """The periodic column's LAMMPS instance (chuteflow.engines.lammps.periodic_chute)."""
    from ..engines.lammps.periodic_chute import PeriodicColumnRun

    return PeriodicColumnRun(spec, numerics, progress=progress)
