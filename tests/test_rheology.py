"""The material's own rheology: the shear cells' inputs, a short real cell, mu(I) and the
nonlocal amplitude fits (studies/rheology/)."""
import math

import numpy as np
import pytest
import xarray as xr
from chuteflow.engines.lammps.shear_cell import KolmogorovCell, ShearCell
from chuteflow.lab import rheology
from netcdf_checks import units_parse_and_name_their_scale

CONTACT = {"kn": 1.0e4, "kt_ratio": 0.2857, "restitution": 0.1, "dt": 5.0e-4, "skin": 0.2}


@pytest.mark.parametrize("kw,needle", [
    ({"inertial_number": 5.0}, "inertial_number"),
    ({"inertial_number": 0.1, "pressure": -1.0}, "pressure"),
    ({"inertial_number": 0.1, "n_grains": 10}, "n_grains"),
    ({"inertial_number": 0.1, "strain": 1.0, "settle_strain": 2.0}, "settle_strain"),
])
def test_bad_shear_cell_is_refused_by_name(kw, needle):
    with pytest.raises(ValueError, match=needle):
        ShearCell(**kw)


@pytest.mark.parametrize("kw,needle", [({"mu_max": 1.5}, "mu_max"),
                                       ({"duration": 10.0, "settle_time": 20.0}, "settle_time")])
def test_bad_kolmogorov_cell_is_refused_by_name(kw, needle):
    with pytest.raises(ValueError, match=needle):
        KolmogorovCell(**kw)


def test_mu_i_fit_recovers_a_known_law_and_flags_a_bound():
    i = np.array([1e-3, 2e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.2])
    mu = rheology.mu_of_i(i, 0.27, 0.85, 0.45)
    r = rheology.fit_mu_i(i, mu, np.full_like(i, 1e-3))
    assert r["mu_s"] == pytest.approx(0.27, abs=1e-3)
    assert r["i_0"] == pytest.approx(0.45, rel=0.02) and not r["i_0_at_bound"]
    # a law whose I_0 lies beyond MU_BOUNDS: the fit says it sits on the bound
    far = rheology.fit_mu_i(i, rheology.mu_of_i(i, 0.27, 1.9, 80.0), np.full_like(i, 1e-3))
    assert far["i_0_at_bound"] or far["mu_2_at_bound"]
    with pytest.raises(ValueError, match=">= 4 points"):
        rheology.fit_mu_i(i[:3], mu[:3], np.full(3, 1e-3))


def test_block_mean_error_covers_a_correlated_series():
    rng = np.random.default_rng(3)
    # AR(1) noise: the naive error is too small, the block error is not
    x = np.zeros(5000)
    for k in range(1, len(x)):
        x[k] = 0.95 * x[k - 1] + rng.normal()
    means = []
    for s in range(40):
        r = np.random.default_rng(s)
        y = np.zeros(2000)
        for k in range(1, len(y)):
            y[k] = 0.95 * y[k - 1] + r.normal()
        means.append(rheology.block_mean(y, 5))
    m = np.array(means)
    assert np.std(m[:, 0]) < 2.5 * np.mean(m[:, 1])
    assert np.std(m[:, 0]) > 0.4 * np.mean(m[:, 1])


def _synthetic_creep(A, n=40, height=40.0, noise=0.0, seed=0):
    y = (np.arange(n) + 0.5) * height / n
    tau = 0.36 * 20.0 * np.cos(2 * math.pi * y / height)
    prof = {"y": y, "tau": tau, "P": np.full(n, 20.0), "height": height,
            "rate": np.zeros(n), "rate_se": np.full(n, 1e-3)}
    rate = rheology.predicted_rate({**prof, "rate": np.sign(tau)}, A, 0.27, 0.86, 0.45)
    prof["rate"] = rate + np.random.default_rng(seed).normal(0, noise, n)
    prof["rate_se"] = np.maximum(np.full(n, max(noise, 1e-4)), 1e-4)
    return prof


def test_nonlocal_amplitude_is_recovered_from_a_synthetic_creep_cell():
    prof = _synthetic_creep(0.6, noise=1e-3)
    r = rheology.fit_nonlocal_amplitude([prof], 0.27, 0.86, 0.45)
    assert r["A"] == pytest.approx(0.6, rel=0.05)
    assert r["A_lo"] < r["A"] < r["A_hi"] and not r["A_at_bound"]


def test_a_short_shear_cell_runs_holds_its_pressure_and_writes_a_clean_file(tmp_path):
    pytest.importorskip("lammps")
    cell = {"inertial_number": 0.1, "n_grains": 200, "strain": 1.5, "settle_strain": 0.5,
            "sample_strain": 0.02, "seed": 1, "pressure": 20.0}
    path = tmp_path / "cell.nc"
    rheology.run_cell(cell, CONTACT, path)
    with xr.open_dataset(path, engine="netcdf4") as ds:
        m = rheology.steady_means(ds)
        assert ds.attrs["stage"] == "rheology_cell"
    assert m["pressure"] == pytest.approx(20.0, rel=0.25)
    assert 0.25 < m["mu"] < 0.55                       # dense flow at I = 0.1
    assert 0.7 < m["fraction"] < 0.85
    assert units_parse_and_name_their_scale([path]) > 0
    assert m["homogeneity"] == pytest.approx(1.0, abs=0.15)  # Lees-Edwards: uniform shear
