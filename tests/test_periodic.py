"""The periodic fully developed column (studies/periodic/): bad geometry refused by name, a
short real run holds its flux exactly, its servo acts, its file reads back."""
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
