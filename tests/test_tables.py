"""The report's tables: a scene's widths with their reported errors and flags, a run's
steady-state and overlap diagnostics."""
import math

from chuteflow.claims.tables import run_row, width_row
from chuteflow.core.io import open_dataset
from conftest import ROOT


def test_a_scenes_row_carries_its_reported_errors_not_the_bootstraps():
    fit = open_dataset(ROOT / "studies/lammps/fits/w10_t0_lid_free.nc")
    row = width_row(fit)
    assert row["scene"] == "w10_t0_lid_free" and row["seeds"] == int(fit.attrs["n_seeds"])
    assert row["β (d)"] == f"{float(fit['beta']):.2f} ± {float(fit['beta_err']):.2f}"
    assert float(fit["beta_err"]) != float(fit["beta_se"])
    assert row["flags"] == "none"


RUN = {"title": "chuteflow DEM run w16_t0_lid_free_s1", "n_grains": 1349, "steady": 1,
       "jammed": 0, "steady_travel": 20.0, "n_windows_measured": 3, "total_travel": 60.0,
       "inertial_number": 3.0e-3, "stepping_seconds": 240.0}


def test_a_runs_row_says_whether_it_was_steady_jammed_or_neither():
    assert run_row(RUN, 0.012, 0.001)["state"] == "steady"
    assert run_row({**RUN, "steady": 0}, 0.0, 0.0)["state"] == "never steady"
    assert run_row({**RUN, "steady": 0, "jammed": 1}, 0.0, 0.0)["state"] == "jammed"
    row = run_row(RUN, 0.012, 0.001)
    assert row["largest overlap (% d)"] == "1.20" and row["run"] == "w16_t0_lid_free_s1"
    assert row["engine"] == "pymunk"
    assert "walls carry (of the weight)" not in row


def test_a_periodic_runs_row_says_what_its_walls_carried():
    row = run_row({**RUN, "engine": "lammps", "control_drag_over_weight": 0.97}, 0.002, 0.0)
    assert row["walls carry (of the weight)"] == "0.970"
    assert not math.isnan(float(row["inertial number"]))
