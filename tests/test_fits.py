"""Shear-zone fits: recover known parameters, flag merged layers, never fail silently."""
import numpy as np
import pytest
from chuteflow import fits


@pytest.mark.parametrize("beta", [2.0, 5.0, 7.0])
def test_recovers_plug_parabola_parameters(beta):
    b = 14.0
    y = np.arange(-b + 0.5, b, 1.0)
    u = fits.plug_parabola(y, b, 1.05, 0.4 / beta ** 2, beta)
    r = fits.fit_shear_zone(y, u, b)
    assert r["beta"] == pytest.approx(beta, rel=1e-3)
    assert r["u_inf"] == pytest.approx(1.05, rel=1e-4)
    assert r["u_wall_lower"] == pytest.approx(0.65, abs=1e-3)
    assert not r["merged"]


def test_tilted_fit_gives_one_beta_per_wall():
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    u = fits.plug_parabola(y, b, 1.1, 0.02, 6.0, 0.05, 3.0)
    r = fits.fit_shear_zone(y, u, b, symmetric=False)
    assert r["beta_lower"] == pytest.approx(6.0, rel=1e-2)
    assert r["beta_upper"] == pytest.approx(3.0, rel=1e-2)


def test_merged_layers_are_bounded_and_flagged():
    b = 5.0
    y = np.arange(-4.5, 5.0, 1.0)
    u = 1.3 - 0.03 * y ** 2  # a parabola across the whole section: no plug
    r = fits.fit_shear_zone(y, u, b)
    assert r["beta"] <= 2 * b
    assert r["merged"]


def test_too_few_points_is_a_clear_error():
    with pytest.raises(fits.FitError, match="finite points"):
        fits.fit_shear_zone(np.array([0.0, 1.0]), np.array([1.0, np.nan]), 5.0)


def test_bootstrap_interval_covers_truth():
    rng = np.random.default_rng(3)
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    truth = fits.plug_parabola(y, b, 1.05, 0.4 / 16, 4.0)
    windows = truth + rng.normal(0, 0.02, (12, len(y)))
    r = fits.bootstrap_fit(y, windows, b, np.repeat([1, 2, 3], 4), n_boot=100)
    assert r["beta_lo"] <= 4.0 <= r["beta_hi"]
    assert r["beta_hi"] - r["beta_lo"] < 3.0
