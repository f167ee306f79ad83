"""Simulate stage: plate-driven quasi-static flow of one scene, sampled in steady state.

The bottom plate descends at constant speed V; in "lid" columns a frictionless lid
presses the top with the saturated Janssen stress.  The measured band is fixed in
the plate's frame, far from plate and lid.  Steady state is declared by the data:
after `min_travel` of plate travel, a window is steady when the flux condition
(paper eq. 1, mass-weighted mean relative displacement = 1) holds within
`steady_flux_tol` and its velocity profile agrees with the previous window's
within `steady_profile_tol`.  A measured window whose flux is off by more than
`steady_loss_tol` withdraws steady state, and so does (under a lid) a whole column
that stops following the plate; steady state must then be shown again.  A column
whose top stands still for 3 windows while the plate recedes has arched and jammed
(grains resting on the plate would otherwise look like a steady plug): the run ends,
flagged `jammed`.  The run stops once `measure_windows` consecutive windows have
been measured from steady onset, or at `max_travel` (then flagged unsteady).

One idea a module: `lid` (the saturated Janssen load, `LidServo`), `steady` (window
statistics, `SteadyMonitor`, `PrecisionTarget`), `sampling` (`Schedule`, `WindowAccumulator`,
`Recorder`, contact geometry), `checkpoint` (`Checkpoint`, `RunState`: saved atomically at
window ends so a killed run resumes; fingerprinted by settings and code), `runfile` (the
run-file contract: `RUN_VARIABLES`, `COLUMN_VARIABLES`, `build_dataset`, the run's attributes)
and `driver` (`SceneRun`: prepare the chute from a packing or a checkpoint, sample, end a
window, conclude into the run file; the stage's I/O edge `run`).  `scene_params` (the section one scene runs with) lives in
chuteflow.core.scene, importable without pymunk.  Reads a packing, writes results/runs/{scene}.nc;
config sections physics and simulate.
"""
from __future__ import annotations

from ..core.scene import WIDE_ONLY, scene_params
from .checkpoint import Checkpoint, RunState, checkpoint_for
from .driver import SceneRun, Setup, make_chute, run, run_scene
from .lid import LidServo, lid_force
from .runfile import (
    COLUMN_VARIABLES,
    DIAG_KEYS,
    GRAIN_DENSITY_G_CM3,
    GRAIN_DIAMETER_MM,
    RUN_VARIABLES,
    WINDOW_KEYS,
    add_column_variables,
    build_dataset,
)
from .sampling import Recorder, Schedule, WindowAccumulator, contact_geometry
from .steady import PrecisionTarget, SteadyMonitor, Verdict, WindowStats, window_profile

__all__ = [
                      "COLUMN_VARIABLES",
                      "DIAG_KEYS",
                      "GRAIN_DENSITY_G_CM3",
                      "GRAIN_DIAMETER_MM",
                      "RUN_VARIABLES",
                      "WIDE_ONLY",
                      "WINDOW_KEYS",
                      "Checkpoint",
                      "LidServo",
                      "PrecisionTarget",
                      "Recorder",
                      "RunState",
                      "SceneRun",
                      "Schedule",
                      "Setup",
                      "SteadyMonitor",
                      "Verdict",
                      "WindowAccumulator",
                      "WindowStats",
                      "add_column_variables",
                      "build_dataset",
                      "checkpoint_for",
                      "contact_geometry",
                      "lid_force",
                      "make_chute",
                      "run",
                      "run_scene",
                      "scene_params",
                      "window_profile",
]
