"""The periodic fully developed column (studies/periodic/): bad geometry refused by name, a
short real run holds its flux exactly, its servo acts, its file reads back."""
import io

import numpy as np
import pytest
import xarray as xr
from chuteflow.engines.lammps.periodic_chute import PeriodicColumn

CONTACT = {"kn": 1.0e4, "kt_ratio": 0.2857, "restitution": 0.1, "dt": 5.0e-4, "skin": 0.2}


@pytest.mark.parametrize("kw,needle", [({"width": 16, "length": 8}, "length"),
                                       ({"width": 16, "length": 20.5}, "whole number"),
                                       ({"width": 2, "length": 10}, "width")])
def test_a_period_too_short_or_a_bad_width_is_refused_by_name(kw, needle):
    with pytest.raises(ValueError, match=needle):
        PeriodicColumn(**kw)


def test_a_short_periodic_column_holds_its_flux_and_servos_its_walls(tmp_path):
    pytest.importorskip("lammps")
    from chuteflow.lab import periodic
    cell = {"width": 8, "length": 10, "plate_speed": 0.1, "settle_travel": 2.0,
            "servo_travel": 1.0, "window_travel": 2.0, "windows": 1, "seed": 1}
    path = tmp_path / "col.nc"
    periodic.run_column(cell, CONTACT, path)
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert ds.attrs["stage"] == "periodic_column" and ds.attrs["column"] == "periodic"
        u = ds["u_window"].values[0]
        m = ds["C_window"].values[0]
        # the flux is a constraint: the grains' mean velocity relative to the walls is V
        assert float(np.sum(u * m) / np.sum(m)) == pytest.approx(1.0, abs=0.02)
        sigma_w = ds["servo_sigma_w"].values
        settle = int(ds["settle_samples"])
        assert len(np.unique(sigma_w[:settle])) > 1          # the servo moved while settling
        assert len(np.unique(sigma_w[settle:])) == 1         # and not while measuring
        assert np.all(np.isfinite(ds["drag_over_weight"].values))
        assert 7.0 < float(ds["gap"].values[-1]) < 9.0       # the rods stay about 2b apart


def test_a_series_runs_only_the_cells_whose_files_are_missing(tmp_path):
    from chuteflow.lab import series
    spec = {"contact": {"kn": 1.0}, "cell": {"n": 5},
            "series": [{"cell": {"p": 20}, "seeds": [1, 2], "values": [0.1, 0.2]}]}
    cells = list(series.blocks(spec, "series", "cell", ("values", "i")))
    assert [(c["seed"], c["i"]) for c, _ in cells] == [(1, 0.1), (1, 0.2), (2, 0.1), (2, 0.2)]
    assert all(c["n"] == 5 and c["p"] == 20 and k == {"kn": 1.0} for c, k in cells)

    def write(cell, contact, path, progress=None):
        path.write_text("x")
    jobs = [(f"c{c['seed']}_{c['i']}", write, c, k) for c, k in cells]
    (tmp_path / "c1_0.1.nc").write_text("done before")
    ran = series.run_missing(jobs, tmp_path, progress=lambda m: None)
    assert ran == ["c1_0.2", "c2_0.1", "c2_0.2"]            # a killed series resumes
    assert (tmp_path / "c1_0.1.nc").read_text() == "done before"
    assert series.run_missing(jobs, tmp_path, progress=lambda m: None) == []
    assert series.run_missing(jobs, tmp_path / "o", only=["c2_0.2"],
                              progress=lambda m: None) == ["c2_0.2"]


def test_a_cells_wall_friction_angle_names_its_file_and_sets_the_coefficient():
    import math

    from chuteflow.lab.periodic import column_args, column_name

    plain = {"width": 16, "length": 20, "seed": 2}
    assert column_name(plain) == "w16_L20_V0.05_s2"
    cell = {**plain, "wall_friction_deg": 10}
    assert column_name(cell) == "w16_L20_V0.05_wf10_s2"
    args = column_args(cell)
    assert "wall_friction_deg" not in args
    assert math.isclose(args["wall_friction"], math.tan(math.radians(10)))


# --- the periodic column as a pipeline scene (scenes.column: periodic) ---------------------
def _periodic_sim(**periodic):
    import yaml
    from conftest import ROOT
    base = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    sim = {**base["simulate"], "engine": "lammps", "plate_speed": 0.2, "window_travel": 2.0,
           "measure_windows": 2}
    sim["periodic"] = {**sim["periodic"], "min_length": 10, "settle_travel": 10.0,
                       "servo_travel": 1.0, "k_mu_start": 0.15, **periodic}
    return base["physics"], sim


@pytest.fixture(scope="module")
def periodic_run(tmp_path_factory):
    """A tiny periodic scene (2b = 6, L = 10) through the simulate stage's edge."""
    pytest.importorskip("lammps")
    from chuteflow.simulate import periodic

    physics, sim = _periodic_sim()
    path = tmp_path_factory.mktemp("periodic") / "w6_t0_periodic_free_s2.nc"
    periodic.run("w6_t0_periodic_free_s2", {"physics": physics, "simulate": sim}, str(path),
                 log=io.StringIO())
    return path, sim


def test_a_periodic_scene_holds_its_flux_and_its_walls_carry_the_weight(periodic_run):
    path, sim = periodic_run
    with xr.open_dataset(path, engine="netcdf4") as ds:
        # the flux is a constraint: every sample's mean displacement relative to the walls
        # is the walls' travel
        assert np.allclose(ds["flux_all"].values, 1.0, atol=0.01)
        sw, settle = ds["control_sigma_w"].values, ds["window_end"].values[0]
        travel = ds["sample_travel"].values
        # the servo started at twice the weight-carrying load and came down while settling,
        # then held still while measuring
        assert sw[travel <= settle].max() > 1.3 * sw[-1]
        assert len(np.unique(sw[travel > settle])) == 1
        drag = float(ds.attrs["control_drag_over_weight"])
        tol = float(ds.attrs["control_drag_tolerance"])
        assert tol == sim["periodic"]["drag_tolerance"]
        assert int(ds.attrs["control_converged"]) == int(abs(drag - 1) <= tol)
        assert int(ds.attrs["steady"]) == int(ds.attrs["control_converged"])
        assert 0.7 < drag < 1.3
        assert 5.5 < float(ds.attrs["control_gap"]) < 6.5      # the rods about 2b apart
        assert ds.attrs["control_K"] > 0


def test_a_periodic_run_file_has_the_lid_scenes_contract_without_the_ends(periodic_run):
    from chuteflow.simulate.runfile import COLUMN_VARIABLES, RUN_VARIABLES

    path, _ = periodic_run
    with xr.open_dataset(path, engine="netcdf4") as ds:
        assert all(name in ds for name, *_ in RUN_VARIABLES)
        assert not any(name in ds for name, *_ in COLUMN_VARIABLES)   # no column along x
        L = float(ds.attrs["periodic_length"])
        assert L == 10 and ds.attrs["band_h_lo"] == 0 and ds.attrs["band_h_hi"] == L
        assert np.all((ds["x"].values >= 0) & (ds["x"].values < L))
        assert np.all(ds["plate_x"].values == L)
        # branch vectors to the nearest image: never longer than two grains
        assert np.abs(ds["lx"].values).max() < 1.3
        # a rod contact's branch vector runs from the grain's centre to its contact point,
        # in one frame: a radius long, pointing away from its wall
        rod = ds["contact_b"].values == -1
        r = ds["radius"].values[ds["contact_a"].values[rod]]
        lx, ly, ay = ds["lx"].values[rod], ds["ly"].values[rod], ds["ay"].values[rod]
        length = np.hypot(lx, ly)
        assert rod.sum() > 100
        assert np.all(length < r + 0.05) and np.all(length > 0.5 * r)
        assert np.all(ly[ay < 0] > 0) and np.all(ly[ay > 0] < 0)
        # the settling window is never measured; the measured ones all hold records
        steady = ds["window_steady"].values
        assert steady[0] == 0 and ds.sizes["window"] == 1 + sim_windows(ds)
        assert set(np.unique(ds["record_sample"].values)) == set(
            np.nonzero(ds["sample_travel"].values > ds["window_end"].values[0] + 1e-9)[0])


def sim_windows(ds) -> int:
    return int(round((ds["window_end"].values[-1] - ds["window_end"].values[0])
                     / ds.attrs["window_travel"]))


def test_profile_and_fit_run_unchanged_on_a_periodic_run(periodic_run, tmp_path):
    import yaml
    from chuteflow.stages import fit as fit_stage
    from chuteflow.stages import profile as profile_stage
    from conftest import ROOT
    base = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    path, _ = periodic_run
    p = {**base["profile"], "allow_unsteady": True, "wall_exclusion": 1.0,
         "fluct_cells": [1.5, 3.0]}
    prof, _ = profile_stage.profile_of_runs([str(path)], p, log=io.StringIO())
    assert prof.attrs["column"] == "periodic" and "col_sigma_x" not in prof
    assert float(prof["flux"]) == pytest.approx(1.0, abs=0.01)
    u = prof["u"].values
    assert np.all(np.isfinite(u)) and u.max() > u[0] and u.max() > u[-1]   # walls slower
    tau = prof["tau"].values
    assert tau[0] < 0 < tau[-1]        # the walls hold the column up: tau antisymmetric
    assert abs(tau[0] + tau[-1]) < 0.3 * (tau[-1] - tau[0])
    pp = tmp_path / "profile.nc"
    profile_stage.run([str(path)], {"profile": p}, str(pp), log=io.StringIO())
    out = tmp_path / "fit.nc"
    fit_stage.run_scene(str(pp), {"fit": {**base["fit"], "n_boot": 20, "seed_variance": None}},
                        str(out), log=io.StringIO())
    with xr.open_dataset(out, engine="netcdf4") as f:
        assert 0 < float(f["beta"]) < 6


@pytest.mark.parametrize("change,needle", [
    ({"engine": "pymunk"}, "simulate.engine: lammps"),
    ({"tilt": 33.0}, "vertical bins only"),
    ({"length": 5.0}, "simulate.periodic.length"),
])
def test_a_periodic_scene_it_cannot_run_is_refused_by_name(change, needle):
    from chuteflow.core.scene import Scene
    from chuteflow.simulate.periodic import PeriodicSceneError, check_scene

    physics, sim = _periodic_sim(**({"length": change["length"]} if "length" in change else {}))
    if "engine" in change:
        sim["engine"] = change["engine"]
    scene = Scene(6.0, change.get("tilt", 0.0), 1, "free", "periodic")
    with pytest.raises(PeriodicSceneError, match=needle):
        check_scene(scene, sim, physics)


def test_the_default_period_is_at_least_2b_and_min_length_in_whole_rods():
    from chuteflow.core.geometry import periodic_length

    q = {"length": None, "min_length": 20}
    assert periodic_length(10, q) == 20 and periodic_length(44, q) == 44
    assert periodic_length(28.5, q) == 29
    assert periodic_length(10, {"length": 24, "min_length": 20}) == 24
    assert periodic_length(21, q, rod_spacing=2.0) == 22


def test_a_change_to_the_periodic_settings_reruns_only_periodic_scenes():
    from chuteflow.core.scene import scene_params

    _, sim = _periodic_sim()
    assert "periodic" not in scene_params(sim, 16, column="lid")
    assert "periodic" not in scene_params(sim, 16, column="full")
    assert scene_params(sim, 16, column="periodic")["periodic"] == sim["periodic"]
