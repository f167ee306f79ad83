"""The stress-fluctuation model: closed forms, solver, and stability at the extremes."""
import math

import numpy as np
import pytest
from chuteflow.fit import adapters
from chuteflow.theory import model
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate


def flow_rate(b, tilt, alpha, dtau, phi=18.0):
    f = lambda y: float(model.velocity_profile(np.array([y]), b, tilt, alpha, dtau, phi)[0])  # noqa: E731
    y0 = math.tan(math.radians(tilt)) * math.tan(math.radians(phi)) * b
    y0 = min(max(y0, -b), b)
    L = min(60 * dtau, b / 4)  # resolve the exponential layers at walls and at y0
    pts = sorted({p for p in (-b, -b + L, y0 - L, y0, y0 + L, b - L, b) if -b <= p <= b})
    total = 0.0
    for lo, hi in zip(pts[:-1], pts[1:]):
        if hi > lo:
            total += integrate.quad(f, lo, hi, epsabs=0, epsrel=1e-13, limit=400)[0]
    return total / (2 * b)


def test_sanity_anchor_wall_velocity():
    u = model.velocity_profile(np.array([-8.0, 8.0]), 8.0, 0.0, 0.43, 0.9)
    assert u == pytest.approx([0.657, 0.657], abs=5e-4)


def test_theta_zero_is_eq6():
    b, a, dt = 8.0, 0.43, 0.9
    y = np.linspace(-b, b, 101)
    sign = np.where(y > 0, 1.0, -1.0)
    eq6 = 1 - a * dt * np.exp((sign * y - b) / dt) + a * dt ** 2 / b * (1 - np.exp(-b / dt))
    np.testing.assert_allclose(model.velocity_profile(y, b), eq6, atol=1e-12)


def test_theta_to_zero_joins_eq6():
    y = np.linspace(-8, 8, 201)
    diff = model.velocity_profile(y, 8.0, 1e-8) - model.velocity_profile(y, 8.0, 0.0)
    assert np.max(np.abs(diff)) < 1e-9


def test_continuous_at_the_flow_limit_and_refuses_beyond():
    phi = 18.0
    limit = 90.0 - phi
    y = np.linspace(-8, 8, 101)
    near = model.velocity_profile(y, 8.0, limit - 1e-7, 0.43, 0.9, phi)
    at = model.velocity_profile(y, 8.0, limit, 0.43, 0.9, phi)
    assert np.all(np.isfinite(at)) and np.all(np.isfinite(near))
    assert np.max(np.abs(near - at)) < 1e-5
    with pytest.raises(model.ModelError, match="flow limit"):
        model.velocity_profile(y, 8.0, limit + 0.01, 0.43, 0.9, phi)


@pytest.mark.parametrize("b,alpha,dtau", [(1e4 * 0.9, 0.43, 0.9), (8.0, 0.43, 1e-3),
                                          (8.0, 10.0, 0.9), (5e3, 10.0, 1e-3 * 5)])
@pytest.mark.parametrize("tilt", [0.0, 33.0, 59.2])
def test_finite_at_extreme_parameters(b, alpha, dtau, tilt):
    y = np.linspace(-b, b, 2001)
    u = model.velocity_profile(y, b, tilt, alpha, dtau)
    assert np.all(np.isfinite(u))
    assert flow_rate(b, tilt, alpha, dtau) == pytest.approx(1.0, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(b=st.floats(2.0, 200.0), alpha=st.floats(0.01, 10.0), dtau=st.floats(0.01, 20.0),
       tilt=st.floats(0.0, 71.9), phi=st.floats(5.0, 30.0))
def test_flow_rate_condition_holds(b, alpha, dtau, tilt, phi):
    tilt = min(tilt, 90 - phi)
    assert flow_rate(b, tilt, alpha, dtau, phi) == pytest.approx(1.0, rel=1e-9)


@settings(max_examples=40, deadline=None)
@given(b=st.floats(2.0, 100.0), alpha=st.floats(0.01, 10.0), dtau=st.floats(0.01, 20.0))
def test_symmetric_in_vertical_bin(b, alpha, dtau):
    y = np.linspace(0, b, 51)
    np.testing.assert_allclose(model.velocity_profile(y, b, 0, alpha, dtau),
                               model.velocity_profile(-y, b, 0, alpha, dtau), rtol=1e-12)


@pytest.mark.parametrize("tilt", [0.0, 20.0, 33.0, 45.0, 59.2, 71.0])
def test_closed_forms_agree_with_the_numerical_solver(tilt):
    b = 8.0
    y = np.linspace(-b, b, 161)
    tau, tau_s = model.stresses(y, b, tilt, 18.0)
    un = model.solve_profile(y, tau, tau_s, 0.43, 0.9, n_fine=20001)
    assert np.max(np.abs(un - model.velocity_profile(y, b, tilt))) < 1e-6


def test_validity_limit_below_paper_largest_tilt():
    lim = model.validity_limit_deg(8.0, 0.43, 0.9, 18.0)
    assert 40.0 < lim < 59.2
    assert model.lower_wall_velocity(8.0, lim, 0.43, 0.9, 18.0) == pytest.approx(0, abs=1e-8)
    assert model.lower_wall_velocity(8.0, 59.2, 0.43, 0.9, 18.0) < 0


def test_bad_parameters_are_refused():
    for kw in ({"alpha": -1}, {"dtau": 0.0}, {"phi_deg": 95.0}):
        with pytest.raises(model.ModelError):
            model.velocity_profile([0.0], 8.0, **kw)
    with pytest.raises(model.ModelError, match="half_width"):
        model.velocity_profile([0.0], -1.0)


@pytest.mark.parametrize("x0", [(0.43, 0.9), (5.0, 0.05), (0.01, 30.0)])
def test_fit_recovers_parameters_from_poor_starts(x0):
    y = np.arange(-7.5, 8.0, 1.0)
    u = model.binned_profile(y, 1.0, 8.0, 0.0, 0.43, 0.9, 18.0)
    r = model.fit_alpha_dtau([{"y": y, "u": u, "u_se": np.full_like(u, 0.01), "half_width": 8.0,
                               "tilt_deg": 0.0}], x0=x0)
    assert r["alpha"] == pytest.approx(0.43, rel=1e-3)
    assert r["dtau"] == pytest.approx(0.9, rel=1e-3)


def test_global_fit_over_several_scenes():
    profs = []
    for b, tilt in ((5.0, 0.0), (8.0, 0.0), (8.0, 45.0)):
        y = np.arange(-b + 0.5, b, 1.0)
        u = model.binned_profile(y, 1.0, b, tilt, 0.5, 1.2, 18.0)
        profs.append({"y": y, "u": u, "u_se": np.full_like(u, 0.01), "half_width": b,
                      "tilt_deg": tilt})
    r = model.fit_alpha_dtau(profs)
    assert r["alpha"] == pytest.approx(0.5, rel=1e-3)
    assert r["dtau"] == pytest.approx(1.2, rel=1e-3)
    assert r["n_points"] == sum(len(p["y"]) for p in profs)


def test_paper_parameters_give_a_3d_layer_fitted_our_way():
    """The baseline every model verdict states: alpha = 0.43, dtau = 0.9, phi = 18 deg give
    beta ~ 3 d at 2b = 16 when fitted like our DEM profiles (not the experiment's 5 d),
    nearly independent of the width, and u < 0 at the lower wall from 55 deg at 2b = 16."""
    from chuteflow.fit import fits
    p = model.PAPER_PARAMETERS
    betas = []
    for w in (10, 16, 28, 44):
        b = w / 2
        y = np.arange(-b + 0.5, b, 1.0)
        u = model.binned_profile(y, 1.0, b, 0.0, p["alpha"], p["dtau"], p["phi_deg"])
        betas.append(fits.fit_shear_zone(y, u, b)["beta"])
    assert betas[1] == pytest.approx(3.0, abs=0.1)
    assert max(betas) - min(betas) < 0.3
    assert model.validity_limit_deg(8.0, p["alpha"], p["dtau"], p["phi_deg"]) == pytest.approx(
        55.0, abs=0.1)


def test_negative_barriers_are_counted_not_hidden():
    assert model.negative_barrier_fraction([0.0, 1.0, 2.0, -3.0], [1.0] * 4) == 0.5
    assert model.negative_barrier_fraction([0.0, 0.5], [1.0, 1.0]) == 0.0


def test_dtau_laws_tell_a_constant_from_a_proportional_dtau():
    """Synthetic profiles made with dtau = 0.1 sigma_mean: the per-width fits recover the
    growing dtau, and the proportional law fits far better than a constant one."""
    profs = []
    for w in (10, 16, 28, 44):
        b = w / 2
        y = np.arange(-b + 0.5, b, 1.0)
        sigma = 2.0 * b                       # stress level grows with the width
        u = model.binned_profile(y, 1.0, b, 0.0, 0.5, 0.1 * sigma, 18.0)
        profs.append({"y": y, "u": u, "u_se": np.full(len(y), 0.01), "half_width": b,
                      "tilt_deg": 0.0, "bin_width": 1.0, "sigma_mean": sigma})
    r = model.dtau_laws(profs, 18.0)
    assert r["dtau"] == pytest.approx([0.1 * p["sigma_mean"] for p in profs], rel=1e-3)
    assert r["prop"]["dtau"] == pytest.approx(0.1, rel=1e-3)
    assert r["prop"]["chi2_per_dof"] < 1e-6 < r["const"]["chi2_per_dof"]
    assert r["beta_prop"][-1] > r["beta_prop"][0]


def test_fit_weights_come_from_at_least_four_windows():
    import xarray as xr
    rng = np.random.default_rng(0)
    uw = 1.0 + rng.normal(0, 0.05, (6, 10))
    ds = xr.Dataset({"u_window": (("window", "y_bin"), uw), "u_se": ("y_bin", np.full(10, 9.9))})
    se = adapters.fit_weights_se(ds)
    assert se == pytest.approx(uw.std(axis=0, ddof=1) / np.sqrt(6))
    few = ds.isel(window=slice(0, 3))
    assert np.all(adapters.fit_weights_se(few) == 9.9)  # too few windows: the profile's own


def test_two_sample_weights_inflate_the_scatter_of_fitted_dtau():
    """The same data (2 seeds x 4 windows) fitted with weights from the 2 seed
    means scatter far more than with weights from the 8 windows (fit_weights_se): the
    inverse variance of a 2-sample standard error is itself wildly noisy."""
    import xarray as xr
    b = 8.0
    y = np.arange(-7.5, 8.0, 1.0)
    u0 = model.binned_profile(y, 1.0, b, 0.0, 0.48, 1.4, 17.0)
    rng = np.random.default_rng(3)
    fitted = {"seeds": [], "windows": []}
    for _ in range(40):
        uw = u0 + 0.04 * rng.standard_normal((8, len(y))) * (0.5 + np.abs(y) / b)
        seed_means = uw.reshape(2, 4, -1).mean(axis=1)
        ds = xr.Dataset({"u_window": (("window", "y_bin"), uw),
                         "u_se": ("y_bin", seed_means.std(0, ddof=1) / np.sqrt(2))})
        for kind, se in (("seeds", ds["u_se"].values), ("windows", adapters.fit_weights_se(ds))):
            prof = {"y": y, "u": uw.mean(0), "u_se": se, "half_width": b, "tilt_deg": 0.0,
                    "bin_width": 1.0}
            fitted[kind].append(model.fit_alpha_dtau([prof], 17.0)["dtau"])
    ratio = np.std(fitted["seeds"]) / np.std(fitted["windows"])
    assert ratio > 1.8, ratio
