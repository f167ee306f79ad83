"""The column along x and the band's force budget, on a real DEM run."""
import copy
import io

import numpy as np
import pytest
from chuteflow import simulate
from chuteflow.core.scene import Scene
from chuteflow.profile import alongflow
from chuteflow.simulate import column, pack
from chuteflow.stages import profile


@pytest.fixture(scope="module")
def run(smoke_config):
    pk = pack.make_packing(Scene(10, 0, 1), smoke_config["pack"], smoke_config["physics"],
                           log=io.StringIO())
    sim = copy.deepcopy(smoke_config["simulate"])
    return simulate.run_scene(Scene(10, 0, 1), pk, smoke_config["physics"], sim,
                              log=io.StringIO()), pk


def test_the_band_budget_closes_window_by_window(run):
    ds, _ = run
    terms = sum(ds[f"budget_{t}"].values for t in ("weight", "wall", "upper", "lower", "other"))
    closure = (terms - ds["budget_inertia"].values) / ds["budget_weight"].values
    assert ds.sizes["window"] >= 3
    assert np.all(np.abs(closure) < 1e-9)          # Newton, to rounding (target: 1%)
    # the band holds grains only: no plate or lid contact, and weight = its grains' mass
    assert np.all(ds["budget_other"].values == 0.0)
    assert np.all(ds["budget_weight"].values > 0)


def test_newton_holds_grain_by_grain_with_contact_persistence_1(run, smoke_config):
    _, pk = run
    p = simulate.scene_params(smoke_config["simulate"], 10)
    setup, ch, _ = simulate.make_chute(Scene(10, 0, 1), pk, smoke_config["physics"], p)
    assert ch.space.collision_persistence == 1
    worst = 0.0
    for _ in range(60):
        vx0 = ch.step_keep_last(20)
        st, ct = ch.state(), ch.contacts()
        f = np.bincount(ct["a"], weights=ct["fx"], minlength=ch.n)
        g = ct["partner"] >= 0
        f -= np.bincount(ct["partner"][g], weights=ct["fx"][g], minlength=ch.n)
        resid = ch.mass * (st["vx"] - vx0) / ch.numerics.dt - ch.mass * setup.gx - f
        worst = max(worst, float(np.abs(resid).max() / ch.mass.min()))
    assert worst < 1e-6


def test_column_fields_hold_every_grain_and_the_whole_wall_force(run):
    ds, _ = run
    total_mass = float(ds["mass"].sum())
    col_mass = ds["column_mass"].sum(("h_slice", "y_cell")).values
    assert np.allclose(col_mass, total_mass, rtol=1e-12)     # mass conservation
    assert np.allclose(ds["column_count"].sum(("h_slice", "y_cell")).values, ds.sizes["grain"])
    # walls carry (part of) the weight: upwards, against the flow
    assert np.all(ds["column_wall_fx"].sum("h_slice").values < 0)


def test_profile_carries_column_fields_and_budget(run, smoke_config, tmp_path):
    ds = run[0].copy()
    ds.attrs.update(wall_seconds=1.0)
    path = tmp_path / "w10_t0_lid_free_s1.nc"
    from chuteflow.core.io import write_dataset
    write_dataset(ds, path)
    prof, _ = profile.profile_of_runs([str(path)], smoke_config["profile"], log=io.StringIO(),
                                      stage=None)
    for key in alongflow.VARIABLES:
        assert key in prof and key + "_se" in prof
    assert abs(float(prof["budget_closure"])) < 1e-9
    # the band sits inside the column, and sigma_x there is of the lid's order
    inband = (prof["h"] >= prof.attrs["band_h_lo"]) & (prof["h"] <= prof.attrs["band_h_hi"])
    sx = float(prof["col_sigma_x"].where(inband).mean())
    assert 0.3 < sx / float(prof["lid_sigma_x"]) < 3.0
    assert prof["col_sigma_x_hy"].dims == ("h", "y_cell")


def test_grid_covers_the_column():
    g = column.grid(5.0, 21.0)
    assert g["h_edges"][-1] >= 21.0 and len(g["y_edges"]) == 6
